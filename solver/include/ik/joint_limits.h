// Joint limits of the planar two-bone limb: an axis-aligned box of shoulder
// and elbow angles, and the closest limit-respecting pose to a target.
//
// Angles are radians in the frames of Pose2: the shoulder absolute from +x,
// the elbow relative to the upper bone. Pure functions: no I/O, no globals.
#ifndef IK_SOLVER_JOINT_LIMITS_H_
#define IK_SOLVER_JOINT_LIMITS_H_

#include "ik/types.h"

namespace ik {

// Slack, radians, within which an angle still satisfies a bound, so that a
// pose whose angle equals a bound up to rounding counts as inside.
inline constexpr double kLimitSlackRad = 1e-12;

// shoulder_angle_rad in [shoulder_min_rad, shoulder_max_rad] and
// elbow_angle_rad in [elbow_min_rad, elbow_max_rad]. Each bound finite and
// within [-pi, pi], min <= max (the service validates this; the functions
// below require it).
struct JointLimits {
  double shoulder_min_rad = 0.0;
  double shoulder_max_rad = 0.0;
  double elbow_min_rad = 0.0;
  double elbow_max_rad = 0.0;
};

// True when both of the pose's angles are within their bounds, allowing
// kLimitSlackRad. Shoulder angles are directions: one also satisfies the
// bounds when it does after adding or subtracting 2 pi, so a shoulder angle
// of +pi satisfies a bound of -pi. Elbow angles are compared as they are
// (+pi and -pi are different bends). Requires finite angles.
bool SatisfiesLimits(const JointLimits& limits, const Pose2& pose);

// The pose within `limits` whose end is closest to `target`: the global
// minimum of |end - target| over the box of angles, when the box contains no
// pose that the unconstrained solver would return (otherwise use that pose).
// Such a minimum lies on the box's boundary, so this is the best of the four
// edges, each solved in closed form (the best angle along an edge is the
// unconstrained one if it is inside the interval, else the nearer endpoint).
// Ties go to the first candidate in a fixed order (corners, then edge
// interiors), so the answer is deterministic. The shoulder angle is returned
// in (-pi, pi] (a bound of -pi comes back as +pi, which satisfies it); the
// elbow angle within [elbow_min_rad, elbow_max_rad]. Positions are the
// forward kinematics of the angles. Preconditions: as SolveTwoBone's for
// limb and target; limits valid as above.
Pose2 ClosestPoseWithinLimits(const Limb2& limb, Vec2 target,
                              const JointLimits& limits);

}  // namespace ik

#endif  // IK_SOLVER_JOINT_LIMITS_H_
