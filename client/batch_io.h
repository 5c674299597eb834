// Batch input and output for `ik batch`: targets from CSV or JSON Lines,
// results to CSV or JSON Lines. No I/O beyond the streams given.
#ifndef IK_CLIENT_BATCH_IO_H_
#define IK_CLIENT_BATCH_IO_H_

#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "client/command_result.h"
#include "client/options.h"

namespace ik::client {

enum class BatchFormat {
  kCsv,    // Header row "x,y", then one "x,y" row per target.
  kJsonl,  // One JSON object {"x": .., "y": ..} per line.
};

// Parses "csv" or "jsonl". Error names `flag` and `text`.
ParseResult<BatchFormat> ParseBatchFormat(std::string_view flag,
                                          std::string_view text);

// Reads every target from `in`. Blank lines are skipped; a trailing "\r" is
// ignored. Error: "line N: <what is wrong, quoting the bad value>", with N
// counted from 1 over all lines; nothing partial is returned on error.
ParseResult<std::vector<Point2>> ReadTargets(std::istream& in,
                                             BatchFormat format);

// One answer of a batch, angles in radians, positions and distances in limb
// units.
struct BatchResultRow {
  Point2 target;
  int outcome = 0;  // ik::v1::Outcome value.
  double shoulder_angle = 0.0;
  double elbow_angle = 0.0;
  double miss_distance = 0.0;
  double end_x = 0.0;
  double end_y = 0.0;
  // Optional columns, present when the request enabled stretch / soften.
  std::optional<double> stretch_factor;
  std::optional<double> soften_distance;
};

// The CSV header line, '\n'-terminated:
// "x,y,outcome,shoulder_angle,elbow_angle,miss_distance,end_x,end_y", then
// ",stretch_factor" and ",soften_distance" when asked for.
std::string CsvResultHeader(bool stretch_factor = false,
                            bool soften_distance = false);

// One output line ('\n'-terminated): a CSV row in header order, or a JSON
// object with the header's names as keys (the optional columns when the row
// has them). Numbers round-trip exactly; the outcome is its enum name.
std::string FormatResultRow(const BatchResultRow& row, BatchFormat format);

}  // namespace ik::client

#endif  // IK_CLIENT_BATCH_IO_H_
