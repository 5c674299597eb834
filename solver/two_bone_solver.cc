// Analytic two-bone IK: classification of the target, then a closed form per
// outcome.
//
// The reached pose avoids acos(): near the stretched and folded boundaries its
// argument approaches +-1, where acos loses half the digits. Instead the elbow
// is placed at distance `along` on the root->target line and `across` off it,
// with `across` from the factored (Heron) form
//   across = sqrt((s - d)(s + d)(d - f)(d + f)) / (2 d)
// whose factors are each computed to full relative precision, and the angles
// come from atan2, which is well conditioned everywhere.
#include "solver/two_bone_solver.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "solver/batch_kernel.h"
#include "solver/forward_kinematics.h"

namespace ik {
namespace {

constexpr double kPi = std::numbers::pi;

// Wraps an angle in [-3pi, 3pi) into (-pi, pi]; every angle the solver forms
// is a sum of two in [-pi, pi]. The batch kernel wraps the same way, so both
// paths round alike.
double WrapAngle(double angle_rad) {
  if (angle_rad > kPi) return angle_rad - 2.0 * kPi;
  if (angle_rad <= -kPi) return angle_rad + 2.0 * kPi;
  return angle_rad;
}

double BendSign(Bend bend) { return bend == Bend::kNegative ? -1.0 : 1.0; }

double Distance(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

// The target relative to the root, in units scaled by a power of two so that
// the longer bone has length in [1, 2). Scaling by a power of two is exact, so
// it changes no digit; it keeps the products below far from overflow and
// underflow for any accepted limb size.
struct ScaledGeometry {
  double upper;
  double lower;
  double sum;         // s
  double difference;  // f
  double distance;    // d; may be +inf for a target far beyond a tiny limb
  double tolerance;   // may be +inf for a huge tolerance
  // Direction of root->target (unscaled differences: atan2 is scale-free).
  double target_angle_rad;
};

ScaledGeometry Scale(const Limb2& limb, Vec2 target, double tolerance) {
  const int exponent =
      std::ilogb(std::max(limb.upper_length, limb.lower_length));
  const auto scaled = [exponent](double value) {
    return std::ldexp(value, -exponent);
  };
  const double dx = target.x - limb.root.x;
  const double dy = target.y - limb.root.y;
  ScaledGeometry g;
  g.upper = scaled(limb.upper_length);
  g.lower = scaled(limb.lower_length);
  g.sum = g.upper + g.lower;
  g.difference = std::abs(g.upper - g.lower);
  g.distance = scaled(std::hypot(dx, dy));
  g.tolerance = scaled(tolerance);
  g.target_angle_rad = std::atan2(dy, dx);
  return g;
}

// Elbow angle of a folded pose for the requested bend: +pi or -pi.
double FoldedElbow(Bend bend) { return BendSign(bend) * kPi; }

// Shoulder angle of the folded pose whose end lies on the ray at
// `direction_rad`: the longer bone points along the ray.
double FoldedShoulder(const ScaledGeometry& g, double direction_rad) {
  return g.upper >= g.lower ? direction_rad : direction_rad + kPi;
}

// The law-of-cosines pose for `bend`; requires f < d < s.
Pose2 ReachedPose(const Limb2& limb, const ScaledGeometry& g, Bend bend) {
  const double d = g.distance;
  const double across =
      std::sqrt((g.sum - d) * (g.sum + d)) *
      std::sqrt((d - g.difference) * (d + g.difference)) / (2.0 * d);
  const double upper_sq_minus_lower_sq =
      (g.upper - g.lower) * (g.upper + g.lower);
  const double along = (upper_sq_minus_lower_sq + d * d) / (2.0 * d);
  const double remaining = (d * d - upper_sq_minus_lower_sq) / (2.0 * d);
  // Angle between the upper bone and the root->target line, and between that
  // line and the lower bone; their sum is pi minus the interior elbow angle.
  const double upper_offset_rad = std::atan2(across, along);
  const double lower_offset_rad = std::atan2(across, remaining);
  const double sign = BendSign(bend);
  const double elbow_rad =
      sign * std::min(upper_offset_rad + lower_offset_rad, kPi);
  const double shoulder_rad =
      WrapAngle(g.target_angle_rad - sign * upper_offset_rad);
  return ForwardKinematics(limb, shoulder_rad, elbow_rad);
}

Solution2 Answer(Outcome outcome, const Pose2& pose, Vec2 target) {
  Solution2 solution;
  solution.outcome = outcome;
  solution.pose = pose;
  solution.miss_distance = Distance(pose.end, target);
  return solution;
}

}  // namespace

double EffectiveTolerance(const Limb2& limb, double requested_tolerance) {
  if (requested_tolerance > 0.0) return requested_tolerance;
  return kDefaultRelativeTolerance * (limb.upper_length + limb.lower_length);
}

Solution2 SolveTwoBone(const Limb2& limb, Vec2 target,
                       const SolveOptions& options) {
  const ScaledGeometry g =
      Scale(limb, target, EffectiveTolerance(limb, options.tolerance));
  const double d = g.distance;
  const Bend bend = options.bend;
  const double stretched_rad = WrapAngle(g.target_angle_rad);
  const double folded_rad = WrapAngle(FoldedShoulder(g, g.target_angle_rad));

  if (d <= g.tolerance) {
    const Vec2 ref = options.reference_direction;
    const double ref_rad =
        (ref.x == 0.0 && ref.y == 0.0) ? 0.0 : std::atan2(ref.y, ref.x);
    // The upper bone points along the reference direction.
    return Answer(Outcome::kTargetAtRoot,
                  ForwardKinematics(limb, WrapAngle(ref_rad), FoldedElbow(bend)),
                  target);
  }
  if (d > g.sum + g.tolerance) {
    return Answer(Outcome::kTooFar, ForwardKinematics(limb, stretched_rad, 0.0),
                  target);
  }
  if (d < g.difference - g.tolerance) {
    return Answer(Outcome::kTooClose,
                  ForwardKinematics(limb, folded_rad, FoldedElbow(bend)),
                  target);
  }
  const double stretch_gap = std::abs(d - g.sum);
  const double fold_gap = std::abs(d - g.difference);
  if (std::min(stretch_gap, fold_gap) <= g.tolerance) {
    const Pose2 pose =
        stretch_gap <= fold_gap
            ? ForwardKinematics(limb, stretched_rad, 0.0)
            : ForwardKinematics(limb, folded_rad, FoldedElbow(bend));
    return Answer(Outcome::kReachedSingular, pose, target);
  }
  Solution2 solution =
      Answer(Outcome::kReached, ReachedPose(limb, g, bend), target);
  solution.has_other_pose = true;
  solution.other_pose = ReachedPose(
      limb, g, bend == Bend::kPositive ? Bend::kNegative : Bend::kPositive);
  return solution;
}

void SolveTwoBoneBatch(const Limb2& limb, std::span<const double> target_x,
                       std::span<const double> target_y,
                       const SolveOptions& options, const BatchOutput& output) {
  internal::SolveBatchKernel(internal::BestIsa(), limb, target_x, target_y,
                             options, output);
}

}  // namespace ik
