// `ik solve` and `ik batch` reach options: joint limits (--limits), stretch
// (--stretch) and soft IK (--soften), parsed from their flag text and copied
// into requests. Like the other flags, only syntax and finiteness are checked
// here; the ranges (bounds within [-pi, pi], min <= max, max_ratio >= 1,
// soften in [0, 1], no two together) are the server's to check, so its
// INVALID_ARGUMENT message shows.
#ifndef IK_CLIENT_REACH_OPTIONS_H_
#define IK_CLIENT_REACH_OPTIONS_H_

#include <string>

#include "client/command_result.h"
#include "client/format.h"
#include "ik/v1/ik.pb.h"

namespace ik::client {

// The flags exactly as typed, and whether each was given.
struct ReachFlags {
  std::string limits;   // "SMIN,SMAX,EMIN,EMAX"
  std::string stretch;  // "MAX_RATIO"
  std::string soften;   // "S"
  bool limits_given = false;
  bool stretch_given = false;
  bool soften_given = false;
};

struct ReachOptions {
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
};

// Parses the flags. --limits takes four finite numbers separated by commas,
// in `limits_unit` (degrees are converted to radians as deg / 180 * pi, so
// that +-180 becomes exactly +-pi); --stretch and --soften one finite number.
// Errors name the flag and the text, e.g. "--limits: expected
// SMIN,SMAX,EMIN,EMAX (four finite numbers), got '1,2'".
ParseResult<ReachOptions> ParseReachOptions(const ReachFlags& flags,
                                            AngleUnit limits_unit);

// Sets limits, stretch and soften of the request from `options` (nothing for
// options not given).
void FillReach(const ReachOptions& options, ik::v1::SolveRequest* request);
void FillReach(const ReachOptions& options, ik::v1::SolveBatchRequest* request);

}  // namespace ik::client

#endif  // IK_CLIENT_REACH_OPTIONS_H_
