// Domain types of the planar two-bone limb, shared by the solver and its users.
//
// Frame: x right, y up. Lengths and positions share the caller's unit; angles
// are radians, counter-clockwise positive. These types carry no validation:
// the functions that take them state their preconditions.
#ifndef IK_SOLVER_TYPES_H_
#define IK_SOLVER_TYPES_H_

#include <string_view>

namespace ik {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

// The upper bone runs root -> elbow, the lower bone elbow -> end effector.
struct Limb2 {
  Vec2 root;
  double upper_length = 1.0;
  double lower_length = 1.0;
};

// The sign of Pose2::elbow_angle_rad: kPositive turns the lower bone
// counter-clockwise relative to the upper bone.
enum class Bend { kPositive, kNegative };

// With d = |target - root|, s = upper + lower, f = |upper - lower| and tol the
// tolerance, the first matching row wins:
//
//   outcome           condition          pose
//   kTargetAtRoot     d <= tol           folded along the reference direction
//   kTooFar           d > s + tol        stretched toward the target
//   kTooClose         d < f - tol        folded, end on the root->target ray
//   kReachedSingular  |d - s| <= tol     the single pose (stretched on the
//                     or |d - f| <= tol  outer boundary, folded on the inner)
//   kReached          otherwise          law of cosines, the requested bend
//
// The values equal those of ik.v1.Outcome, so the service converts with a
// cast (checked by static_asserts there); 0 is deliberately unused.
enum class Outcome {
  kReached = 1,
  kReachedSingular = 2,
  kTooFar = 3,
  kTooClose = 4,
  kTargetAtRoot = 5,
  // Joint limits exclude the pose the table gives: the answer is the
  // limit-respecting pose closest to the target.
  kLimited = 6,
};

// Number of Outcome values plus one, for arrays indexed by outcome value.
inline constexpr int kOutcomeSlots = 7;

// Lower-case name of an outcome ("reached", "too_far", ...), for labels and
// logs.
std::string_view OutcomeName(Outcome outcome);

// True for the outcomes in which the end effector is on the target.
constexpr bool IsReached(Outcome outcome) {
  return outcome == Outcome::kReached || outcome == Outcome::kReachedSingular;
}

struct Pose2 {
  // The upper bone's absolute angle from +x, in (-pi, pi].
  double shoulder_angle_rad = 0.0;
  // The lower bone's angle relative to the upper bone, in [-pi, pi];
  // 0 = straight, +-pi = folded back.
  double elbow_angle_rad = 0.0;
  Vec2 elbow;
  Vec2 end;
};

}  // namespace ik

#endif  // IK_SOLVER_TYPES_H_
