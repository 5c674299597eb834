// The file formats of `ik batch` and `ik batch --3d`: targets from CSV or
// JSON Lines, results to CSV or JSON Lines. No I/O beyond the streams given.
#ifndef IK_CLIENT_BATCH_IO_H_
#define IK_CLIENT_BATCH_IO_H_

#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "client/options.h"

namespace ik::client {

enum class BatchFormat {
  kCsv,    // Header row "x,y" (or "x,y,z"), then one row per target.
  kJsonl,  // One JSON object {"x": .., "y": ..} (and "z") per line.
};

// Parses "csv" or "jsonl". Error (InvalidArgument) names `flag` and `text`.
absl::StatusOr<BatchFormat> ParseBatchFormat(std::string_view flag,
                                             std::string_view text);

// Reads every target from `in`: CSV with the header row x,y, or JSON Lines
// {"x": .., "y": ..} (other keys ignored). Blank lines are skipped; a
// trailing "\r" and a UTF-8 byte order mark are ignored. Errors:
// InvalidArgument "line N: <what is wrong, quoting the bad value>", with N
// counted from 1 over all lines; DataLoss "reading failed" when the stream
// fails. Nothing partial is returned on error.
absl::StatusOr<std::vector<Point2>> ReadTargets(std::istream& in,
                                                BatchFormat format);

// As ReadTargets, for spatial targets: the CSV header row is x,y,z and each
// JSON object needs "z" too.
absl::StatusOr<std::vector<Point3>> ReadTargets3d(std::istream& in,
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

// One answer of a spatial batch.
struct Batch3dResultRow {
  Point3 target;
  int outcome = 0;  // ik::v1::Outcome value.
  Point3 elbow;
  Point3 end;
  double elbow_angle = 0.0;  // Radians, [0, pi].
  double miss_distance = 0.0;
  // Present only when the batch asked for stretch / soften.
  std::optional<double> stretch_factor;
  std::optional<double> soften_distance;
};

// "x,y,z,outcome,elbow_x,elbow_y,elbow_z,end_x,end_y,end_z,elbow_angle,
// miss_distance", then ",stretch_factor" with stretch and ",soften_distance"
// with soften, and "\n".
std::string CsvResult3dHeader(bool stretch = false, bool soften = false);

// As FormatResultRow, for a spatial answer in CsvResult3dHeader's order.
std::string FormatResult3dRow(const Batch3dResultRow& row, BatchFormat format);

}  // namespace ik::client

#endif  // IK_CLIENT_BATCH_IO_H_
