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
#include "ik/two_bone_solver.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "ik/forward_kinematics.h"
#include "solver/batch_kernel.h"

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
  double distance;    // d; used only where f < d < s, so never overflows
  // The outcome table is evaluated unscaled: inputs are bounded by
  // kMaxMagnitude, so these never overflow, while scaled values may (a
  // target 1e10 from a 1e-300 limb) and then every comparison would be
  // inf against inf.
  double unscaled_distance;
  double unscaled_sum;
  double unscaled_difference;
  double unscaled_tolerance;
  // root->target, unscaled (directions are scale-free).
  double dx;
  double dy;
  // Unit vector along root->target; (1, 0) when the target is at the root.
  double cos_target;
  double sin_target;
  // 2^k as two factors (scaled * unscale_a * unscale_b is unscaled).
  double unscale_a;
  double unscale_b;
};

constexpr double kSmallestNormal = std::numeric_limits<double>::min();

// Bits of a double: the exponent field and where it starts.
constexpr int kExponentBias = 1023;
constexpr int kMantissaBits = 52;
constexpr std::uint64_t kExponentMask = 0x7ff;

// std::ilogb for a positive finite `value`, from its bits when it is normal
// (libm's ilogb and ldexp are calls that cost as much as a square root each).
int BinaryExponent(double value) {
  const int field = static_cast<int>(
      (std::bit_cast<std::uint64_t>(value) >> kMantissaBits) & kExponentMask);
  return field == 0 ? std::ilogb(value) : field - kExponentBias;
}

// 2^exponent for an exponent of a normal double ([-1022, 1023]).
double PowerOfTwo(int exponent) {
  return std::bit_cast<double>(
      static_cast<std::uint64_t>(exponent + kExponentBias) << kMantissaBits);
}

ScaledGeometry Scale(const Limb2& limb, Vec2 target, double tolerance) {
  // Multiplying by 2^-k is exact (and cheaper than ldexp per value); as two
  // factors 2^-(k/2) and 2^-(k - k/2), so that neither overflows even for a
  // subnormal limb (k down to -1074, so each factor's exponent is within
  // [-537, 537]).
  const int exponent =
      BinaryExponent(std::max(limb.upper_length, limb.lower_length));
  const double scale_a = PowerOfTwo(-(exponent / 2));
  const double scale_b = PowerOfTwo(-(exponent - exponent / 2));
  const auto scaled = [scale_a, scale_b](double value) {
    return value * scale_a * scale_b;
  };
  const double dx = target.x - limb.root.x;
  const double dy = target.y - limb.root.y;
  ScaledGeometry g;
  g.upper = scaled(limb.upper_length);
  g.lower = scaled(limb.lower_length);
  g.sum = g.upper + g.lower;
  g.difference = std::abs(g.upper - g.lower);
  const double distance = internal::RobustDistance(dx, dy);
  // Used only where f < d < s (reached). A distance that underflows when
  // scaled (a subnormal target beside a unit limb with equal bones, f = 0)
  // must stay > 0, or the law of cosines divides by zero; the smallest
  // normal double is far below the pose's rounding.
  g.distance = std::max(scaled(distance), kSmallestNormal);
  g.unscaled_distance = distance;
  g.unscaled_sum = limb.upper_length + limb.lower_length;
  g.unscaled_difference = std::abs(limb.upper_length - limb.lower_length);
  g.unscaled_tolerance = tolerance;
  g.dx = dx;
  g.dy = dy;
  g.cos_target = distance > 0.0 ? dx / distance : 1.0;
  g.sin_target = distance > 0.0 ? dy / distance : 0.0;
  g.unscale_a = PowerOfTwo(exponent / 2);
  g.unscale_b = PowerOfTwo(exponent - exponent / 2);
  return g;
}

// ForwardKinematics(limb, shoulder_angle_rad, 0): both bones along one
// angle, so one sine and cosine serve both (forward kinematics takes them
// again for shoulder + 0). Bit-identical to it: cos(a + 0) == cos(a), and
// sin(a + 0) differs from sin(a) only in the sign of a zero, which the sums
// below cannot show for the angles the solver passes (atan2 of a difference
// from the root).
Pose2 StretchedPose(const Limb2& limb, double shoulder_angle_rad) {
  const double c = std::cos(shoulder_angle_rad);
  const double s = std::sin(shoulder_angle_rad);
  const double upper_dx = limb.upper_length * c;
  const double upper_dy = limb.upper_length * s;
  Pose2 pose;
  pose.shoulder_angle_rad = shoulder_angle_rad;
  pose.elbow_angle_rad = 0.0;
  pose.elbow = {limb.root.x + upper_dx, limb.root.y + upper_dy};
  pose.end = {limb.root.x + (upper_dx + limb.lower_length * c),
              limb.root.y + (upper_dy + limb.lower_length * s)};
  return pose;
}

// Elbow angle of a folded pose for the requested bend: +pi or -pi.
double FoldedElbow(Bend bend) { return BendSign(bend) * kPi; }

// Shoulder angle of the folded pose whose end lies on the ray at
// `direction_rad`: the longer bone points along the ray.
double FoldedShoulder(const ScaledGeometry& g, double direction_rad) {
  return g.upper >= g.lower ? direction_rad : direction_rad + kPi;
}

// The two law-of-cosines poses, for `bend` and its mirror image; requires
// f < d < s. Each angle is one atan2 of well-conditioned arguments: the
// shoulder of the upper bone's direction (the target direction turned by the
// angle at the root, cos = along/u, sin = across/u), the elbow of
//   tan(elbow) = across * d / (along * remaining - across^2),
// the tangent-sum of the angles the two bones make with the target line.
// Positions are closed-form rather than forward kinematics of the angles
// (which would cost four sincos): the elbow lies `along` the target line and
// `across` off it, the end is the target. They agree with the forward
// kinematics of the returned angles to rounding.
void ReachedPoses(const Limb2& limb, Vec2 target, const ScaledGeometry& g,
                  Bend bend, Pose2* pose, Pose2* other_pose) {
  const double d = g.distance;
  // In ratio form, so that nothing underflows for a target very close to the
  // root of a limb with (nearly) equal bones, where d^2 would: the factors
  // are positive in this branch; the max() only makes that independent of
  // the caller.
  const double upper_sq_minus_lower_sq =
      (g.upper - g.lower) * (g.upper + g.lower);
  // One division for the three ratios: d >= the smallest normal double, so
  // 1 / d is finite; (d + f) / d is in [1, 2), so the product under the
  // second root underflows no sooner than (d - f) / d alone.
  const double inverse_d = 1.0 / d;
  const double across =
      0.5 * std::sqrt(std::max(0.0, (g.sum - d) * (g.sum + d))) *
      std::sqrt(std::max(0.0, (d - g.difference) * inverse_d) *
                ((d + g.difference) * inverse_d));
  const double offset = upper_sq_minus_lower_sq * (0.5 * inverse_d);
  const double along = offset + 0.5 * d;
  const double remaining = 0.5 * d - offset;
  const double elbow_rad =
      std::atan2(across * d, along * remaining - across * across);
  const double c = g.cos_target, s = g.sin_target;
  // The upper bone (scaled) for each bend: a positive bend puts the elbow
  // clockwise of the target line.
  const Vec2 positive_upper{c * along + s * across, s * along - c * across};
  const Vec2 negative_upper{c * along - s * across, s * along + c * across};
  const auto make_pose = [&](Vec2 upper, double signed_elbow_rad) {
    Pose2 p;
    p.shoulder_angle_rad = WrapAngle(std::atan2(upper.y, upper.x));
    p.elbow_angle_rad = signed_elbow_rad;
    p.elbow = {limb.root.x + upper.x * g.unscale_a * g.unscale_b,
               limb.root.y + upper.y * g.unscale_a * g.unscale_b};
    p.end = target;
    return p;
  };
  const bool positive = bend == Bend::kPositive;
  *pose = make_pose(positive ? positive_upper : negative_upper,
                    positive ? elbow_rad : -elbow_rad);
  *other_pose = make_pose(positive ? negative_upper : positive_upper,
                          positive ? -elbow_rad : elbow_rad);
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

namespace {

// The outcome table (with stretch when `stretch` is enabled); no soften, no
// limits.
Solution2 SolveTable(const Limb2& limb, Vec2 target,
                     const SolveOptions& options,
                     const StretchOptions& stretch) {
  const ScaledGeometry g =
      Scale(limb, target, EffectiveTolerance(limb, options.tolerance));
  const double d = g.unscaled_distance;
  const double sum = g.unscaled_sum, difference = g.unscaled_difference;
  const double tolerance = g.unscaled_tolerance;
  const Bend bend = options.bend;
  // Only the unreached outcomes need the target's angle.
  const auto stretched_rad = [&g] { return WrapAngle(std::atan2(g.dy, g.dx)); };
  const auto folded_rad = [&g] {
    return WrapAngle(FoldedShoulder(g, std::atan2(g.dy, g.dx)));
  };

  if (d <= tolerance) {
    const Vec2 ref = options.reference_direction;
    const double ref_rad =
        (ref.x == 0.0 && ref.y == 0.0) ? 0.0 : std::atan2(ref.y, ref.x);
    // The upper bone points along the reference direction.
    return Answer(
        Outcome::kTargetAtRoot,
        ForwardKinematics(limb, WrapAngle(ref_rad), FoldedElbow(bend)), target);
  }
  // Every boundary is a comparison of one computed gap (d - s, f - d) with
  // the tolerance, the same gaps the singular test below uses: comparing d
  // with a rounded s + tol instead could leave a target that is neither too
  // far nor singular, yet beyond reach (and the reached formula would take
  // the square root of a negative number). A correctly rounded difference has
  // the sign of the exact one, so the reached branch really has f < d < s.
  if (d - sum > tolerance) {
    const double factor =
        stretch.enabled ? StretchFactor(stretch, d, sum, tolerance) : 1.0;
    if (factor > 1.0) {
      const Limb2 scaled{limb.root, limb.upper_length * factor,
                         limb.lower_length * factor};
      Solution2 solution =
          Answer(d - factor * sum <= tolerance ? Outcome::kReachedSingular
                                               : Outcome::kTooFar,
                 StretchedPose(scaled, stretched_rad()), target);
      solution.stretch_factor = factor;
      return solution;
    }
    return Answer(Outcome::kTooFar, StretchedPose(limb, stretched_rad()),
                  target);
  }
  if (difference - d > tolerance) {
    return Answer(Outcome::kTooClose,
                  ForwardKinematics(limb, folded_rad(), FoldedElbow(bend)),
                  target);
  }
  const double stretch_gap = std::abs(d - sum);
  const double fold_gap = std::abs(d - difference);
  if (std::min(stretch_gap, fold_gap) <= tolerance) {
    const Pose2 pose =
        stretch_gap <= fold_gap
            ? StretchedPose(limb, stretched_rad())
            : ForwardKinematics(limb, folded_rad(), FoldedElbow(bend));
    return Answer(Outcome::kReachedSingular, pose, target);
  }
  Pose2 pose, other_pose;
  ReachedPoses(limb, target, g, bend, &pose, &other_pose);
  // The end is the target itself: the miss is exactly 0 (no hypot needed).
  Solution2 solution;
  solution.outcome = Outcome::kReached;
  solution.pose = pose;
  solution.miss_distance = 0.0;
  solution.has_other_pose = true;
  solution.other_pose = other_pose;
  return solution;
}

// The limits rule of SolveTwoBone applied to the unlimited `solution`.
Solution2 ApplyLimits(const Limb2& limb, Vec2 target, const JointLimits& limits,
                      Solution2 solution) {
  const bool mirror_allowed = solution.outcome == Outcome::kReached &&
                              solution.has_other_pose &&
                              SatisfiesLimits(limits, solution.other_pose);
  if (!SatisfiesLimits(limits, solution.pose)) {
    if (mirror_allowed) {
      solution.pose = solution.other_pose;
      solution.miss_distance = Distance(solution.pose.end, target);
    } else {
      solution = Answer(Outcome::kLimited,
                        ClosestPoseWithinLimits(limb, target, limits), target);
    }
  }
  solution.has_other_pose = false;
  solution.other_pose = Pose2{};
  return solution;
}

}  // namespace

Solution2 SolveTwoBone(const Limb2& limb, Vec2 target,
                       const SolveOptions& options) {
  if (options.limits) {
    return ApplyLimits(limb, target, *options.limits,
                       SolveTable(limb, target, options, StretchOptions{}));
  }
  if (options.soften > 0.0) {
    const double dx = target.x - limb.root.x;
    const double dy = target.y - limb.root.y;
    const double d = internal::RobustDistance(dx, dy);
    const double softened = SoftenedDistance(
        options.soften, d, limb.upper_length + limb.lower_length);
    if (softened < d) {
      // d > softened >= 0 here. Direction first, then length, so that a
      // target far from a tiny limb loses no digits.
      const Vec2 aim{limb.root.x + dx / d * softened,
                     limb.root.y + dy / d * softened};
      Solution2 solution = SolveTable(limb, aim, options, StretchOptions{});
      solution.miss_distance = Distance(solution.pose.end, target);
      solution.soften_distance = d - softened;
      solution.has_other_pose = false;
      solution.other_pose = Pose2{};
      return solution;
    }
    return SolveTable(limb, target, options, StretchOptions{});
  }
  return SolveTable(limb, target, options, options.stretch);
}

void SolveTwoBoneBatch(const Limb2& limb, std::span<const double> target_x,
                       std::span<const double> target_y,
                       const SolveOptions& options, const BatchOutput& output) {
  const bool shaped = options.limits.has_value() || options.stretch.enabled ||
                      options.soften > 0.0;
  if (!shaped) {
    internal::SolveBatchKernel(internal::BestIsa(), limb, target_x, target_y,
                               options, output);
    std::fill(output.stretch_factor.begin(), output.stretch_factor.end(), 1.0);
    std::fill(output.soften_distance.begin(), output.soften_distance.end(),
              0.0);
    return;
  }
  for (std::size_t i = 0; i < target_x.size(); ++i) {
    const Solution2 s = SolveTwoBone(limb, {target_x[i], target_y[i]}, options);
    output.outcome[i] = s.outcome;
    internal::StoreIfWanted(output.shoulder_angle_rad, i,
                            s.pose.shoulder_angle_rad);
    internal::StoreIfWanted(output.elbow_angle_rad, i, s.pose.elbow_angle_rad);
    internal::StoreIfWanted(output.miss_distance, i, s.miss_distance);
    internal::StoreIfWanted(output.end_x, i, s.pose.end.x);
    internal::StoreIfWanted(output.end_y, i, s.pose.end.y);
    internal::StoreIfWanted(output.stretch_factor, i, s.stretch_factor);
    internal::StoreIfWanted(output.soften_distance, i, s.soften_distance);
  }
}

}  // namespace ik
