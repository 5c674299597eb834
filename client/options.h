// Command-line values of `ik` as text, and their conversion to typed options.
// Local checks are limited to syntax and finiteness; range checks on limb
// values (e.g. lengths > 0) are left to the server so its message shows.
#ifndef IK_CLIENT_OPTIONS_H_
#define IK_CLIENT_OPTIONS_H_

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "client/channel.h"
#include "ik/v1/ik.pb.h"

namespace ik::client {

// A point or direction in the plane, limb units.
struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

// A point in space, limb units.
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// One limb plus the solve settings shared by solve, batch and load.
struct LimbOptions {
  double upper_length = 0.0;  // Limb units; the server requires > 0.
  double lower_length = 0.0;  // Limb units; the server requires > 0.
  Point2 root;
  ik::v1::Bend bend = ik::v1::BEND_POSITIVE;
  double tolerance = 0.0;  // Limb units; 0 = the server's default.
};

// The limb flags exactly as typed.
struct LimbFlags {
  std::string upper;
  std::string lower;
  std::string root = "0,0";
  std::string bend = "positive";
  std::string tolerance = "0";
};

// The spatial limb and the settings shared by solve3 and batch3.
struct Limb3Options {
  double upper_length = 0.0;  // Limb units; the server requires > 0.
  double lower_length = 0.0;  // Limb units; the server requires > 0.
  Vec3 root;
  Vec3 pole;
  double tolerance = 0.0;  // Limb units; 0 = the server's default.
  // --stretch R: stretch enabled with max_ratio R (the server checks R >= 1).
  std::optional<double> stretch_max_ratio;
  double soften = 0.0;  // --soften S; the server checks S in [0, 1].
  // --elbow-limits MIN,MAX: bounds on the interior bend, radians (0
  // straight, pi folded); the server checks 0 <= MIN <= MAX <= pi.
  std::optional<std::pair<double, double>> elbow_limits_rad;
};

// `text` without leading and trailing spaces and tabs.
std::string_view Trim(std::string_view text);

// `text` in single quotes for an error message, cut to `max_chars` (with
// "...") when longer.
std::string Quoted(std::string_view text,
                   std::size_t max_chars = std::string_view::npos);

// Every parser below returns an InvalidArgument status whose message is the
// one line `ik` prints after "ik: ".

// Parses a finite decimal number ("1", "-2.5", "1e3"; surrounding blanks
// allowed). Error: "<flag>: expected a finite number, got '<text>'".
absl::StatusOr<double> ParseFiniteNumber(std::string_view flag,
                                         std::string_view text);

// The two bone lengths of a limb, limb units (the server requires > 0).
struct BoneLengths {
  double upper = 0.0;
  double lower = 0.0;
};

// Parses --upper and then --lower as finite numbers; the error names the
// first flag at fault.
absl::StatusOr<BoneLengths> ParseBoneLengths(std::string_view upper,
                                             std::string_view lower);

// Parses "x,y" into two finite numbers. Error names `flag` and `text`.
absl::StatusOr<Point2> ParsePoint(std::string_view flag, std::string_view text);

// Parses "x,y,z" into three finite numbers. Error:
// "<flag>: expected x,y,z (three finite numbers), got '<text>'".
absl::StatusOr<Vec3> ParseVec3(std::string_view flag, std::string_view text);

// `text` cut at every comma ("1,,2" gives "1", "", "2"; "" gives one empty
// field).
std::vector<std::string_view> SplitAtCommas(std::string_view text);

// Parses "positive" or "negative". Error names `flag` and `text`.
absl::StatusOr<ik::v1::Bend> ParseBend(std::string_view flag,
                                       std::string_view text);

// Parses --answer-fields: a comma-separated list of the arrays a batch
// answer should hold, each the lower-case name of a BatchAnswerField without
// its prefix ("angles,miss_distance"): outcome, angles, end, miss_distance,
// stretch_factor, soften_distance, and elbow when `spatial`. Order and
// repeats are free; outcome is always answered. Error names `flag`, the bad
// name and the accepted ones.
absl::StatusOr<std::vector<ik::v1::BatchAnswerField>> ParseAnswerFields(
    std::string_view flag, std::string_view text, bool spatial);

// The command-line name of a BatchAnswerField ("miss_distance").
std::string AnswerFieldName(ik::v1::BatchAnswerField field);

// Parses a decimal integer in [min, max]. Error names `flag`, `text` and the
// range.
absl::StatusOr<std::int64_t> ParseInteger(std::string_view flag,
                                          std::string_view text,
                                          std::int64_t min, std::int64_t max);

// Parses a duration: a non-negative decimal number followed by "ms", "s" or
// "m" ("500ms", "10s", "1.5m"), which must come to at least 1 ms and at most
// `max`. Error names `flag`, `text` and the accepted forms.
absl::StatusOr<std::chrono::milliseconds> ParseDuration(
    std::string_view flag, std::string_view text,
    std::chrono::milliseconds max);

// The largest --timeout-seconds accepted, seconds.
inline constexpr double kMaxTimeoutSeconds = 86400.0;

// Converts --server to a gRPC target. One host:port, or a URI with a
// resolver scheme (dns:///NAME:PORT, ipv4:, ipv6:, unix:), is kept as given;
// a comma-separated list of IP addresses ("127.0.0.1:50051,127.0.0.1:50052",
// IPv6 as [::1]:50051) becomes the static target "ipv4:A:P,B:P" (or
// "ipv6:..."), one address per server, to use with --lb round_robin. Error
// names --server and the entry at fault.
absl::StatusOr<std::string> ParseServerTarget(std::string_view server);

// Parses --lb: "pick_first" (gRPC's default) or "round_robin".
absl::StatusOr<LoadBalancing> ParseLoadBalancing(std::string_view flag,
                                                 std::string_view text);

// Converts --server (see ParseServerTarget) and --timeout-seconds (seconds,
// finite, in (0, 86400]).
absl::StatusOr<ConnectionOptions> ParseConnectionOptions(
    std::string_view server, std::string_view timeout_seconds);

// Converts the limb flags (--upper, --lower, --root, --bend, --tolerance).
absl::StatusOr<LimbOptions> ParseLimbOptions(const LimbFlags& flags);

// Copies the limb part of `options` into `limb`.
void FillLimb(const LimbOptions& options, ik::v1::Limb2* limb);

// Sets the limb, pole, tolerance, stretch, soften and elbow limits of a
// spatial request from `options` (stretch and elbow limits only when set).
void FillSolve3Request(const Limb3Options& options,
                       ik::v1::Solve3Request* request);
void FillSolve3Request(const Limb3Options& options,
                       ik::v1::Solve3BatchRequest* request);

// Copies `point` into `vec`.
void SetVec3(const Vec3& point, ik::v1::Vec3* vec);

}  // namespace ik::client

#endif  // IK_CLIENT_OPTIONS_H_
