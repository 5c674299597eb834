// `ik solve3` and `ik batch --3d`: the spatial limb with a pole through
// IkService.Solve3 and IkService.Solve3Batch.
#ifndef IK_CLIENT_SOLVE3_H_
#define IK_CLIENT_SOLVE3_H_

#include <cstdint>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "client/batch_io.h"
#include "client/channel.h"
#include "client/command_result.h"
#include "ik/v1/ik.pb.h"

namespace ik::client {

// A point in space, limb units.
struct Point3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// Parses "x,y,z" into three finite numbers. Error:
// "<flag>: expected x,y,z (three finite numbers), got '<text>'".
ParseResult<Point3> ParsePoint3(std::string_view flag, std::string_view text);

// The spatial limb and the settings shared by solve3 and batch --3d.
struct Limb3Options {
  double upper_length = 0.0;  // Limb units; the server requires > 0.
  double lower_length = 0.0;  // Limb units; the server requires > 0.
  Point3 root;
  Point3 pole;
  double tolerance = 0.0;  // Limb units; 0 = the server's default.
  // --stretch R: stretch enabled with max_ratio R (the server checks R >= 1).
  std::optional<double> stretch_max_ratio;
  double soften = 0.0;  // --soften S; the server checks S in [0, 1].
};

struct Solve3Options {
  Limb3Options limb;
  Point3 target;      // Limb units.
  bool json = false;  // Canonical proto JSON instead of text.
};

// A readable multi-line answer (ends with '\n'): outcome, elbow and end
// positions, elbow angle (rad), bend normal, miss distance, stretch factor
// and soften distance. Numbers read back exactly.
std::string FormatSolve3Text(const ik::v1::Solve3Response& response);

// Calls Solve3 with a deadline and writes the answer to `out` (text or
// JSON). Returns Ok, or Failure with "Solve3 failed: CODE: message".
CommandResult RunSolve3(const ConnectionOptions& connection,
                        const Solve3Options& options, std::ostream& out);

// Reads every 3D target from `in`: CSV with the header row x,y,z, or JSON
// Lines {"x": .., "y": .., "z": ..} (other keys ignored). Blank lines are
// skipped. Error: "line N: <what is wrong, quoting the bad value>".
ParseResult<std::vector<Point3>> ReadTargets3(std::istream& in,
                                              BatchFormat format);

// One answer of a 3D batch.
struct Batch3ResultRow {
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
std::string CsvResult3Header(bool stretch = false, bool soften = false);

// One output line: a CSV row in header order or a JSON object with the
// header's names as keys (the optional columns when the row has them).
std::string FormatResult3Row(const Batch3ResultRow& row, BatchFormat format);

struct Batch3Options {
  Limb3Options limb;
  std::string in_path;   // "-" reads `stdin_stream`.
  std::string out_path;  // "-" writes `stdout_stream`.
  BatchFormat format = BatchFormat::kCsv;
  std::int64_t chunk_size = 10000;  // Targets per call, >= 1.
};

// As RunBatch (batch.h), with Solve3Batch calls: every target checked first,
// then chunks in order, one row per target. Failure message
// "Solve3Batch failed: CODE: message".
CommandResult RunBatch3(const ConnectionOptions& connection,
                        const Batch3Options& options,
                        std::istream& stdin_stream,
                        std::ostream& stdout_stream);

}  // namespace ik::client

#endif  // IK_CLIENT_SOLVE3_H_
