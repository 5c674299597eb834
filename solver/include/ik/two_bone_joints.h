// Two-bone IK on a skeleton's joint frames: three model-space joint matrices
// in, local correction rotations out (what an animation runtime or a robot
// rig applies directly), exact in double precision.
//
// Applying a correction: a joint's new model matrix is its old one times the
// rotation matrix of its correction, M' = M * R(q) (R the Hamilton active
// rotation), and descendants keep their local transforms, so they follow.
// For a joint whose own local scale is uniform this is local' = local * q.
//
// Example:
//   ik::JointsRequest r{.root_joint = shoulder, .elbow_joint = elbow,
//                       .end_joint = wrist, .target = {1, 0, 1},
//                       .pole = {0, 0, 5}};
//   if (ik::ValidateJointsRequest(r)) return;  // an error: refuse the request
//   ik::JointsSolution s = ik::SolveTwoBoneJoints(r);
//   Apply(s.root_correction, s.elbow_correction);
//
// Root coordinates. The solve happens in the root joint's coordinates (through
// the inverse of its matrix), so any scale, shear or mirror the root carries
// from its parents drops out. There the chain is root (the origin) -> elbow e
// -> end n, and the elbow joint is a rotation and translation of the root
// times a positive uniform scale, so its correction turns the lower bone about
// the hinge axis a = unit(L * elbow_axis) (L the elbow's linear part in root
// coordinates) through e. Tolerance, soften, elbow_angle_rad, elbow_limits,
// the outcome table, the degenerate-pole test and every cross product and
// sense of rotation below are in root coordinates (under a mirrored root a
// right-handed turn there is left-handed in model space); elbow, end,
// miss_distance and the returned frames are in model space.
//
// Hinge. As the hinge turns by t the squared distance root -> end is
// A + B cos t + C sin t: the end runs on a circle about the axis line through
// e. With h = n . a (the circle's offset along the axis from the root) and
// rho, r the distances of the root and of the end from the axis line, the
// hinge reaches exactly [d_min, d_max] = [hypot(h, |rho - r|),
// hypot(h, rho + r)], inside [|upper - lower|, upper + lower] with equality
// for an axis perpendicular to both bones. The axis need not be
// perpendicular: any axis parallel to neither bone is solved exactly. A
// positive turn opens the elbow when a . ((root - e) x (end - e)) > 0
// (ozz-animation's mid_axis rule); every answer is on that opening branch,
// whatever the input pose. The outcome table (Outcome in types.h, with
// s = d_max and f = d_min), the closest poses, soften and the limits use the
// hinge's own d_min and d_max.
//
// Pole and twist. The elbow lies in the half-plane bounded by the
// root -> target line that holds the pole. A straight or folded limb (the
// elbow within kPoleLineThreshold, as a sine, of the root -> end line) turns
// the side it would bend to, unit(a x u) with u the root -> target direction,
// toward the pole. Then the whole chain turns by twist_angle_rad,
// right-handed about u. A degenerate pole (two_bone_3d.h's rule: within
// kPoleLineThreshold of the root -> target line, or at the root) keeps the
// input pose's bend side: the root turns by the smallest rotation that puts
// the end on the target ray, then the twist; within 2 * kPoleLineThreshold
// of a half turn it turns half-way round the bend plane's normal first (so
// the bend keeps its sense about the hinge), then the smallest rest.
// Target at the root: the limb folds with the upper bone toward the pole
// (unchanged when the pole is at the root), by the smallest rotation; the twist
// is ignored.
//
// Weight. Both corrections are interpolated from the identity (normalised
// linear interpolation after making w >= 0, as ozz-animation). outcome and
// soften_distance are those of the full-weight solve, and the limits bind
// the full-weight answer; elbow, end, elbow_angle_rad, miss_distance and the
// frames describe the weighted answer.
//
// Quaternions returned are canonical: unit, w >= 0, and at w = 0 the first
// non-zero of x, y, z positive. No stretch: a skeleton's bone lengths are its
// own. Pure functions: no I/O, no globals, no exceptions, thread-safe;
// SolveTwoBoneJoints does not allocate.
#ifndef IK_SOLVER_TWO_BONE_JOINTS_H_
#define IK_SOLVER_TWO_BONE_JOINTS_H_

#include <optional>
#include <string>

#include "ik/two_bone_3d.h"
#include "ik/types.h"

namespace ik {

// A joint's model-space transform as a skeleton composes it: the columns of
// its affine matrix (a point p maps to x_axis * p.x + y_axis * p.y +
// z_axis * p.z + origin). The axes may carry scale, shear or a mirror
// (negative determinant) from the joint's parents.
struct Frame3 {
  Vec3 x_axis{1.0, 0.0, 0.0};
  Vec3 y_axis{0.0, 1.0, 0.0};
  Vec3 z_axis{0.0, 0.0, 1.0};
  Vec3 origin;
};

// A rotation as a unit quaternion: (x, y, z) the vector part, w the scalar
// part; the default is the identity.
struct Quat {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double w = 1.0;
};

// The tolerances of ValidateJointsRequest's tests.
//
// The elbow joint's linear part in root coordinates, L, must be a rotation
// times a positive uniform scale: with k = trace(L^T L) / 3, every entry of
// L^T L - k I at most kJointRigidityTolerance * k, and det L > 0. The same
// test (any sign of det) decides whether end_joint's frame is a rotation
// times a uniform scale, as end_rotation needs.
inline constexpr double kJointRigidityTolerance = 1e-6;
// A frame is invertible when the determinant of its three axes, each divided
// by its length, exceeds this in magnitude (the volume of the unit axes: a
// measure independent of scale), and no axis is shorter than
// 1 / kMaxMagnitude.
inline constexpr double kFrameSingularityThreshold = 1e-12;
// The hinge axis is parallel to a bone when the sine of the angle between
// them (in root coordinates) is at most this.
inline constexpr double kHingeParallelThreshold = 1e-6;

struct JointsRequest {
  Frame3 root_joint;   // shoulder or hip
  Frame3 elbow_joint;  // elbow or knee (a descendant of root_joint)
  Frame3 end_joint;    // wrist or ankle (a descendant of elbow_joint)
  // Model space: where end_joint's origin should go.
  Vec3 target;
  // Model-space point: the elbow bends toward it.
  Vec3 pole;
  // Hinge axis in elbow_joint's space, any non-zero length (normalised here).
  Vec3 elbow_axis{0.0, 0.0, 1.0};
  double twist_angle_rad = 0.0;
  // In [0, 1].
  double weight = 1.0;
  // Soft IK (reach_shaping.h) in [0, 1]; 0 = off. total_length is d_max.
  double soften = 0.0;
  // Absolute, root units, >= 0; 0 selects kDefaultRelativeTolerance *
  // (upper + lower), the bone lengths in root coordinates.
  double tolerance = 0.0;
  // Unset = none. Not with soften > 0.
  std::optional<HingeLimits> elbow_limits;
  // Model-space rotation for end_joint, any non-zero length (normalised here);
  // unset = end_joint keeps its local rotation.
  std::optional<Quat> end_rotation;
  // In [0, 1]; the end rotation's own weight, times weight.
  double end_rotation_weight = 1.0;
};

struct JointsSolution {
  Outcome outcome = Outcome::kReached;
  Quat root_correction;   // root_joint's local space
  Quat elbow_correction;  // elbow_joint's local space: a turn about elbow_axis
  Quat end_correction;    // end_joint's local space; identity without
                          // end_rotation
  Vec3 elbow;             // model space, after the corrections
  Vec3 end;               // model space, after the corrections
  // Interior bend after the corrections, radians in [0, pi], root
  // coordinates: 0 straight, pi folded.
  double elbow_angle_rad = 0.0;
  double miss_distance = 0.0;    // |end - target|, model units
  double soften_distance = 0.0;  // |target - softened target|, root units
  // The three joints' model frames after the corrections.
  Frame3 root_joint;
  Frame3 elbow_joint;
  Frame3 end_joint;
};

// A refused request: the field as the proto names it ("elbow_joint",
// "elbow_axis", "weight", "elbow_limits.min_angle", ...) and a message that
// names the field, the rule and the value ("weight must be in [0, 1], got
// 1.5").
struct JointsInputError {
  std::string field;
  std::string message;
};

// Checks every precondition of SolveTwoBoneJoints; nullopt when the request
// may be solved. In order, the first failure wins:
//   root_joint, elbow_joint, end_joint: every value finite with magnitude
//     <= kMaxMagnitude and the frame invertible (kFrameSingularityThreshold);
//   target, pole: finite with magnitude <= kMaxMagnitude;
//   elbow_axis: finite and non-zero;
//   elbow_joint, then target and pole: within kMaxMagnitude in root
//     coordinates;
//   elbow_joint: the upper bone (root -> elbow) of non-zero length; the
//     elbow a rotation and translation of the root times a positive uniform
//     scale (kJointRigidityTolerance);
//   end_joint: the lower bone (elbow -> end) of non-zero length;
//   elbow_axis: parallel to neither bone (kHingeParallelThreshold);
//   twist_angle (finite), weight ([0, 1]), soften ([0, 1]), tolerance
//     (finite, >= 0, <= kMaxMagnitude);
//   elbow_limits: each bound finite, 0 <= min <= max <= pi, and no soften;
//   end_rotation: finite and non-zero, and end_joint's frame a rotation times
//     a non-zero uniform scale (a mirror allowed); end_rotation_weight in
//     [0, 1].
// NaN fails every range test.
std::optional<JointsInputError> ValidateJointsRequest(
    const JointsRequest& request);

// Solves the chain (see the file comment for the rules).
//
// Precondition: ValidateJointsRequest(request) returned nullopt.
//
// Returns, by outcome (d = |target - root| in root coordinates, s = d_max,
// f = d_min, tol the tolerance; the rows of Outcome in types.h):
//   kReached:         the end on the target to rounding with full weight:
//                     about 1e-15 of the chain's size, times the condition
//                     number of root_joint's axes when they are scaled
//                     unevenly. Also for an elbow frame rigid only to
//                     kJointRigidityTolerance: the hinge turn is refined by
//                     Newton's method through its exact matrix (the table's
//                     d_min and d_max are the circle model's, to that
//                     tolerance).
//   kReachedSingular: the hinge at d_max or d_min, whichever d is nearer.
//   kTooFar:          the hinge at d_max, end on the root -> target ray.
//   kTooClose:        the hinge at d_min, end on the root -> target ray.
//   kTargetAtRoot:    the hinge at d_min, the upper bone toward the pole.
//   kLimited:         elbow_limits exclude the pose above: the hinge at the
//                     bend within the limits whose end is closest to the
//                     target, end on the root -> target ray (at the root:
//                     the upper bone toward the pole). When the limits
//                     admit no reachable bend at all (a skewed hinge cannot
//                     straighten fully), the reachable bend nearest them.
// A pose the table gives within tol of the limits is kept (at the limit) with
// the table's outcome, so a target reached exactly at a limit is kReached.
// With soften > 0 the solve aims at the softened target on the ray at
// SoftenedDistance(soften, d, d_max) (outcome that of the softened target).
// With end_rotation, end_correction turns end_joint's model rotation (the
// rotation factor of its polar decomposition, negated under a mirror) from
// the one it has after the weighted corrections toward end_rotation on the
// shortest arc, by weight * end_rotation_weight.
// Never returns NaN or infinity.
JointsSolution SolveTwoBoneJoints(const JointsRequest& request);

}  // namespace ik

#endif  // IK_SOLVER_TWO_BONE_JOINTS_H_
