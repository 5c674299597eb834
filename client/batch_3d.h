// `ik batch3`: many targets for one spatial limb with a pole through
// IkService.Solve3Batch.
#ifndef IK_CLIENT_BATCH_3D_H_
#define IK_CLIENT_BATCH_3D_H_

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "client/batch.h"
#include "client/batch_io.h"
#include "client/channel.h"
#include "client/command_result.h"
#include "client/options.h"

namespace ik::client {

// What `ik batch3` reads, sends and writes.
struct Batch3CommandOptions {
  Limb3Options limb;
  std::string in_path;   // "-" reads `stdin_stream`.
  std::string out_path;  // "-" writes `stdout_stream`.
  BatchFormat format = BatchFormat::kCsv;
  std::int64_t chunk_size = kDefaultChunkSize;  // Targets per call, >= 1.
  // The arrays to ask for (Solve3BatchRequest.answer_fields; elbow allowed);
  // empty = all. The output holds only their columns (CsvResult3Header).
  std::vector<ik::v1::BatchAnswerField> answer_fields;
};

// As RunBatch (batch.h), with Solve3Batch calls: every target checked first,
// then chunks in order, one row per target. Failure message
// "Solve3Batch failed: CODE: message".
CommandResult RunBatch3(const ConnectionOptions& connection,
                        const Batch3CommandOptions& options,
                        std::istream& stdin_stream,
                        std::ostream& stdout_stream);

}  // namespace ik::client

#endif  // IK_CLIENT_BATCH_3D_H_
