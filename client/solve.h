// `ik solve`: one target through IkService.Solve.
#ifndef IK_CLIENT_SOLVE_H_
#define IK_CLIENT_SOLVE_H_

#include <ostream>

#include "client/channel.h"
#include "client/command_result.h"
#include "client/format.h"
#include "client/options.h"
#include "client/reach_shaping_flags.h"

namespace ik::client {

// What `ik solve` sends and how it prints the answer.
struct SolveCommandOptions {
  LimbOptions limb;
  Point2 target;                         // Limb units.
  Point2 reference_direction{1.0, 0.0};  // Used only for a target at the root.
  AngleUnit unit = AngleUnit::kRadians;  // Angles in the output.
  bool json = false;           // Canonical proto JSON instead of text.
  ReachShaping reach_shaping;  // Limits (radians), stretch, soften.
};

// Calls Solve with a deadline and writes the answer to `out` (text, or JSON
// with angles converted first when unit is degrees; the text shows
// stretch_factor and soften_distance when options.reach_shaping enables
// them). Returns Ok, or Failure with "Solve failed: CODE: message" when the
// RPC fails.
CommandResult RunSolve(const ConnectionOptions& connection,
                       const SolveCommandOptions& options, std::ostream& out);

}  // namespace ik::client

#endif  // IK_CLIENT_SOLVE_H_
