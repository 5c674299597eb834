// Reach shaping for `ik solve` and `ik batch` (the solver's term, see
// ik/reach_shaping.h): joint limits (--limits), stretch (--stretch) and soft
// IK (--soften), parsed from their flag text and copied into requests. Like the
// other flags, only syntax and finiteness are checked here; the ranges (bounds
// within [-pi, pi], min <= max, max_ratio >= 1, soften in [0, 1], no two
// together) are the server's to check, so its INVALID_ARGUMENT message shows.
#ifndef IK_CLIENT_REACH_SHAPING_FLAGS_H_
#define IK_CLIENT_REACH_SHAPING_FLAGS_H_

#include <string>

#include "absl/status/statusor.h"
#include "client/format.h"
#include "ik/v1/ik.pb.h"

namespace ik::client {

// The flags exactly as typed, and whether each was given.
struct ReachShapingFlags {
  std::string limits;        // "SMIN,SMAX,EMIN,EMAX"
  std::string stretch;       // "MAX_RATIO"
  std::string soften;        // "S"
  std::string elbow_limits;  // "MIN,MAX" (spatial limbs)
  bool limits_given = false;
  bool stretch_given = false;
  bool soften_given = false;
  bool elbow_limits_given = false;
};

// The reach shaping a request asks for.
struct ReachShaping {
  // Joint limits, radians (converted from degrees when parsed so).
  bool has_limits = false;
  double shoulder_min_rad = 0.0;
  double shoulder_max_rad = 0.0;
  double elbow_min_rad = 0.0;
  double elbow_max_rad = 0.0;
  // Stretch: enabled with this max_ratio.
  bool stretch = false;
  double stretch_max_ratio = 1.0;
  // Soft IK; 0 = off (and not sent).
  double soften = 0.0;
  // The spatial limb's bounds on its interior bend, radians.
  bool has_elbow_limits = false;
  double elbow_min_angle_rad = 0.0;
  double elbow_max_angle_rad = 0.0;
};

// Parses the flags. --limits takes four finite numbers separated by commas,
// in `limits_unit` (degrees are converted to radians as deg / 180 * pi, so
// that +-180 becomes exactly +-pi); --elbow-limits two, in the same unit;
// --stretch and --soften one finite number.
// Errors (InvalidArgument) name the flag and the text, e.g. "--limits: expected
// SMIN,SMAX,EMIN,EMAX (four finite numbers), got '1,2'".
absl::StatusOr<ReachShaping> ParseReachShaping(const ReachShapingFlags& flags,
                                               AngleUnit limits_unit);

// Sets limits, stretch and soften of the request from `options` (nothing for
// options not given).
void FillReachShaping(const ReachShaping& options,
                      ik::v1::SolveRequest* request);
void FillReachShaping(const ReachShaping& options,
                      ik::v1::SolveBatchRequest* request);

}  // namespace ik::client

#endif  // IK_CLIENT_REACH_SHAPING_FLAGS_H_
