// Command-line values of `ik` as text, and their conversion to typed options.
// Local checks are limited to syntax and finiteness; range checks on limb
// values (e.g. lengths > 0) are left to the server so its message shows.
#ifndef IK_CLIENT_OPTIONS_H_
#define IK_CLIENT_OPTIONS_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "client/channel.h"
#include "client/command_result.h"
#include "ik/v1/ik.pb.h"

namespace ik::client {

// A point or direction in the plane, limb units.
struct Point2 {
  double x = 0.0;
  double y = 0.0;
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

// `text` without leading and trailing spaces and tabs.
std::string_view Trim(std::string_view text);

// `text` in single quotes for an error message, cut to `max_chars` (with
// "...") when longer.
std::string Quoted(std::string_view text,
                   std::size_t max_chars = std::string_view::npos);

// Parses a finite decimal number ("1", "-2.5", "1e3"; surrounding blanks
// allowed). Error: "<flag>: expected a finite number, got '<text>'".
ParseResult<double> ParseFiniteNumber(std::string_view flag,
                                      std::string_view text);

// Parses "x,y" into two finite numbers. Error names `flag` and `text`.
ParseResult<Point2> ParsePoint(std::string_view flag, std::string_view text);

// Parses "positive" or "negative". Error names `flag` and `text`.
ParseResult<ik::v1::Bend> ParseBend(std::string_view flag,
                                    std::string_view text);

// Parses a decimal integer in [min, max]. Error names `flag`, `text` and the
// range.
ParseResult<std::int64_t> ParseInteger(std::string_view flag,
                                       std::string_view text, std::int64_t min,
                                       std::int64_t max);

// Parses a duration: a non-negative decimal number followed by "ms", "s" or
// "m" ("500ms", "10s", "1.5m"), which must come to at least 1 ms and at most
// `max`. Error names `flag`, `text` and the accepted forms.
ParseResult<std::chrono::milliseconds> ParseDuration(
    std::string_view flag, std::string_view text,
    std::chrono::milliseconds max);

// The largest --timeout accepted, seconds.
inline constexpr double kMaxTimeoutSeconds = 86400.0;

// Converts --server to a gRPC target. One host:port, or a URI with a
// resolver scheme (dns:///NAME:PORT, ipv4:, ipv6:, unix:), is kept as given;
// a comma-separated list of IP addresses ("127.0.0.1:50051,127.0.0.1:50052",
// IPv6 as [::1]:50051) becomes the static target "ipv4:A:P,B:P" (or
// "ipv6:..."), one address per server, to use with --lb round_robin. Error
// names --server and the entry at fault.
ParseResult<std::string> ParseServerTarget(std::string_view server);

// Parses --lb: "pick_first" (gRPC's default) or "round_robin".
ParseResult<LoadBalancing> ParseLoadBalancing(std::string_view flag,
                                              std::string_view text);

// Converts --server (see ParseServerTarget) and --timeout (seconds, finite,
// in (0, 86400]).
ParseResult<ConnectionOptions> ParseConnectionOptions(
    std::string_view server, std::string_view timeout_seconds);

// Converts the limb flags (--upper, --lower, --root, --bend, --tolerance).
ParseResult<LimbOptions> ParseLimbOptions(const LimbFlags& flags);

// Copies the limb part of `options` into `limb`.
void FillLimb(const LimbOptions& options, ik::v1::Limb2* limb);

}  // namespace ik::client

#endif  // IK_CLIENT_OPTIONS_H_
