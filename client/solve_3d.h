// `ik solve3`: one target for the spatial limb with a pole through
// IkService.Solve3.
#ifndef IK_CLIENT_SOLVE_3D_H_
#define IK_CLIENT_SOLVE_3D_H_

#include <ostream>
#include <string>

#include "client/channel.h"
#include "client/command_result.h"
#include "client/options.h"
#include "ik/v1/ik.pb.h"

namespace ik::client {

// What `ik solve3` sends and how it prints the answer.
struct Solve3CommandOptions {
  Limb3Options limb;
  Vec3 target;        // Limb units.
  bool json = false;  // Canonical proto JSON instead of text.
};

// A readable multi-line answer (ends with '\n'): outcome, elbow and end
// positions, elbow angle (rad), bend normal, miss distance, stretch factor
// and soften distance. Numbers read back exactly.
std::string FormatSolve3Text(const ik::v1::Solve3Response& response);

// Calls Solve3 with a deadline and writes the answer to `out` (text or
// JSON). Returns Ok, or Failure with "Solve3 failed: CODE: message".
CommandResult RunSolve3(const ConnectionOptions& connection,
                        const Solve3CommandOptions& options, std::ostream& out);

}  // namespace ik::client

#endif  // IK_CLIENT_SOLVE_3D_H_
