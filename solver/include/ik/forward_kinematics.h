// Forward kinematics of the planar two-bone limb.
#ifndef IK_SOLVER_FORWARD_KINEMATICS_H_
#define IK_SOLVER_FORWARD_KINEMATICS_H_

#include "ik/types.h"

namespace ik {

// Returns the pose whose angles are `shoulder_angle_rad` (absolute, from +x)
// and `elbow_angle_rad` (relative to the upper bone), with the elbow and end
// positions those angles give. The angles are stored as given (no wrapping).
//
// The bone offsets are summed before the root is added, so positions carry a
// rounding error of about 1e-16 * (|root| + upper + lower) and no more.
// Preconditions: finite inputs. Finite inputs give finite outputs unless a
// position itself exceeds the double range.
Pose2 ForwardKinematics(const Limb2& limb, double shoulder_angle_rad,
                        double elbow_angle_rad);

}  // namespace ik

#endif  // IK_SOLVER_FORWARD_KINEMATICS_H_
