// `ik batch`: many targets for one limb through IkService.SolveBatch.
#ifndef IK_CLIENT_BATCH_H_
#define IK_CLIENT_BATCH_H_

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "client/batch_io.h"
#include "client/channel.h"
#include "client/command_result.h"
#include "client/options.h"
#include "client/reach_shaping_flags.h"

namespace ik::client {

inline constexpr std::int64_t kDefaultChunkSize = 10000;

struct BatchCommandOptions {
  LimbOptions limb;
  std::string in_path;                          // "-" reads `stdin_stream`.
  std::string out_path;                         // "-" writes `stdout_stream`.
  BatchFormat format = BatchFormat::kCsv;       // Input and output alike.
  std::int64_t chunk_size = kDefaultChunkSize;  // Targets per call, >= 1.
  // Limits (radians), stretch, soften for every target; the output gains a
  // stretch_factor / soften_distance column when stretch / soften is on.
  ReachShaping reach_shaping;
  // The arrays to ask for (SolveBatchRequest.answer_fields); empty = all.
  // The output holds only their columns (CsvResultHeader).
  std::vector<ik::v1::BatchAnswerField> answer_fields;
};

// The output columns of a batch: those of `answer_fields` (every one when
// empty), stretch_factor / soften_distance only when stretch / soften is on.
BatchAnswerSelection BatchColumns(
    const std::vector<ik::v1::BatchAnswerField>& answer_fields, bool stretch,
    bool soften);

// Reads and checks every target first, then sends them in order as
// SolveBatch calls of at most chunk_size targets (each with its own deadline)
// and writes one result per target, in input order. Returns Ok; Usage when
// the input cannot be opened or is malformed (then nothing is sent and the
// output is not opened) or the output cannot be opened; Failure when a call
// fails ("SolveBatch failed: CODE: message"; the output then holds the
// results of the chunks before it) or writing fails.
CommandResult RunBatch(const ConnectionOptions& connection,
                       const BatchCommandOptions& options,
                       std::istream& stdin_stream, std::ostream& stdout_stream);

}  // namespace ik::client

#endif  // IK_CLIENT_BATCH_H_
