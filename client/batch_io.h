// The file formats of `ik batch` and `ik batch3`: targets from CSV or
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
#include "proto/batch_answer_fields.h"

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
absl::StatusOr<std::vector<Vec3>> ReadTargets3(std::istream& in,
                                               BatchFormat format);

// One answer of a batch, angles in radians, positions and distances in limb
// units. Every column after the outcome is optional: present when the batch
// asked for its array (--answer-fields; stretch_factor and soften_distance
// only when the request enabled stretch / soften).
struct BatchResultRow {
  Point2 target;
  int outcome = 0;  // ik::v1::Outcome value.
  std::optional<double> shoulder_angle;
  std::optional<double> elbow_angle;
  std::optional<double> miss_distance;
  std::optional<double> end_x;
  std::optional<double> end_y;
  std::optional<double> stretch_factor;
  std::optional<double> soften_distance;
};

// The CSV header line, '\n'-terminated: "x,y,outcome", then of
// ",shoulder_angle,elbow_angle" (columns.angles), ",miss_distance",
// ",end_x,end_y" (columns.end), ",stretch_factor" and ",soften_distance"
// those `columns` holds, in that order.
std::string CsvResultHeader(const BatchAnswerSelection& columns);

// One output line ('\n'-terminated): a CSV row in header order (the columns
// the row has), or a JSON object with the header's names as keys. Numbers
// round-trip exactly; the outcome is its enum name.
std::string FormatResultRow(const BatchResultRow& row, BatchFormat format);

// One answer of a spatial batch; optional columns as in BatchResultRow.
struct Batch3ResultRow {
  Vec3 target;
  int outcome = 0;  // ik::v1::Outcome value.
  std::optional<Vec3> elbow;
  std::optional<Vec3> end;
  std::optional<double> elbow_angle;  // Radians, [0, pi].
  std::optional<double> miss_distance;
  std::optional<double> stretch_factor;
  std::optional<double> soften_distance;
};

// "x,y,z,outcome", then of ",elbow_x,elbow_y,elbow_z" (columns.elbow),
// ",end_x,end_y,end_z" (columns.end), ",elbow_angle" (columns.angles),
// ",miss_distance", ",stretch_factor" and ",soften_distance" those `columns`
// holds, in that order, and "\n".
std::string CsvResult3Header(const BatchAnswerSelection& columns);

// As FormatResultRow, for a spatial answer in CsvResult3Header's order.
std::string FormatResult3Row(const Batch3ResultRow& row, BatchFormat format);

}  // namespace ik::client

#endif  // IK_CLIENT_BATCH_IO_H_
