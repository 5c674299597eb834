// Analytic (closed-form) inverse kinematics of the planar two-bone limb.
//
// Given a limb and a target, finds the shoulder and elbow angles that put the
// end effector on the target, or the closest pose when no pose can. Pure
// functions: no I/O, no globals, no allocation, thread-safe.
//
// Example:
//   ik::Limb2 limb{.root = {0, 0}, .upper_length = 104, .lower_length = 185};
//   ik::Solution2 s = ik::SolveTwoBone(limb, {150, 160}, {});
//   if (ik::IsReached(s.outcome)) Use(s.pose.shoulder_angle_rad, ...);
#ifndef IK_SOLVER_TWO_BONE_SOLVER_H_
#define IK_SOLVER_TWO_BONE_SOLVER_H_

#include <cstddef>
#include <optional>
#include <span>

#include "ik/joint_limits.h"
#include "ik/reach_shaping.h"
#include "ik/types.h"

namespace ik {

// Tolerance used when SolveOptions::tolerance is 0, relative to the total
// length upper + lower.
inline constexpr double kDefaultRelativeTolerance = 1e-9;

// Largest magnitude accepted for any length, coordinate or tolerance. Bounding
// inputs this far below the double range (1.8e308) means no sum or difference
// the solver forms can overflow, so finite inputs always give finite answers.
inline constexpr double kMaxMagnitude = 1e300;

struct SolveOptions {
  // Which of the two mirror-image poses to return; also the sign of the
  // elbow angle (+pi or -pi) of folded poses, so a target moving through the
  // too-close zone never flips the limb.
  Bend bend = Bend::kPositive;
  // Absolute distance in limb units, >= 0. 0 selects
  // kDefaultRelativeTolerance * (upper_length + lower_length).
  double tolerance = 0.0;
  // Where the upper bone points when the target is at the root. Any length;
  // the zero vector means +x.
  Vec2 reference_direction{1.0, 0.0};
  // Joint limits (joint_limits.h); unset = none. When set, stretch and soften
  // are ignored (the service refuses the combination).
  std::optional<JointLimits> limits = std::nullopt;
  // Stretch (reach_shaping.h); off by default. max_ratio finite and >= 1.
  StretchOptions stretch = {};
  // Soft IK (reach_shaping.h), in [0, 1]; 0 = off. When > 0, stretch is
  // ignored (the service refuses the combination).
  double soften = 0.0;
};

struct Solution2 {
  Outcome outcome = Outcome::kReached;
  // The pose for the requested bend, or the closest reachable pose. A
  // kReached pose's elbow and end are in closed form (the end is the target
  // itself), other poses' are ForwardKinematics of their angles; either way
  // they equal ForwardKinematics to rounding (~1e-16 of |root| + upper +
  // lower).
  Pose2 pose;
  // |pose.end - target| in limb units; 0 when kReached.
  double miss_distance = 0.0;
  // Only for kReached: the mirror-image pose with the opposite bend.
  bool has_other_pose = false;
  Pose2 other_pose;
  // How much stretch scaled the bones, >= 1; 1 when not stretched.
  double stretch_factor = 1.0;
  // |target - softened target|, limb units (see reach_shaping.h); 0 when
  // soften is off or not in effect.
  double soften_distance = 0.0;
};

// The tolerance SolveTwoBone applies for `requested_tolerance` (0 = default).
double EffectiveTolerance(const Limb2& limb, double requested_tolerance);

// Solves the limb for `target` (same frame and unit as limb.root).
//
// Preconditions (the service validates them; violating them is a programming
// error): lengths finite and in (0, kMaxMagnitude]; coordinates, tolerance and
// reference direction finite with magnitude <= kMaxMagnitude; tolerance >= 0.
//
// Returns, by outcome (see Outcome for when each applies):
//   kReached:         the law-of-cosines pose for options.bend; the end is
//                     within ~1e-15 * (|root| + upper + lower) of the target.
//   kReachedSingular: stretched toward the target (elbow 0) or folded
//                     (elbow +-pi), whichever boundary d is nearer.
//   kTooFar:          stretched toward the target; miss = d - s.
//   kTooClose:        folded, end on the ray root->target at distance f;
//                     miss = f - d.
//   kTargetAtRoot:    folded, upper bone along the reference direction.
//
// With every option below off (the defaults) the answer is bit-identical to
// that of a solver without them. The options, in the order they apply:
//   soften > 0: with d = |target - root|, s = upper + lower and
//     d' = SoftenedDistance(soften, d, s): when d' < d the solver solves the
//     softened target t' on the ray root->target at distance d' with the
//     rules above; outcome and pose are t''s, soften_distance = d - d',
//     miss_distance = |end - target| (so it includes soften_distance), and
//     there is no other_pose. When d' == d (d <= s - soften * s) the answer
//     is exactly the one without soften.
//   stretch.enabled, d - s > tol (tolerance as EffectiveTolerance): both
//     bones scale by k = StretchFactor(stretch, d, s, tol) and the limb points
//     straight at the target (elbow 0), positions from the scaled lengths;
//     kReachedSingular when d - k * s <= tol, else kTooFar with miss
//     ~ d - k * s. stretch_factor = k (1 in every other case).
//   limits set (then soften and stretch are ignored): the answer above is
//     returned when its pose satisfies the limits (SatisfiesLimits); else, if
//     the outcome is kReached and the mirror pose satisfies them, the mirror
//     pose as kReached; else ClosestPoseWithinLimits as kLimited with
//     miss_distance = |end - target|. other_pose is never set with limits.
// Never returns NaN or infinity. Computation is scaled by a power of two of
// the bone lengths, so accuracy is the same for limbs from 1e-300 to 1e300.
Solution2 SolveTwoBone(const Limb2& limb, Vec2 target,
                       const SolveOptions& options);

// Packed answers of SolveTwoBoneBatch. outcome has the batch's size; every
// other span is either of the batch's size or empty (not written, and where
// the work is separate, not computed: without both angle spans the kernel
// skips its atan2 calls, without end_x, end_y and miss_distance the end
// positions).
struct BatchOutput {
  std::span<Outcome> outcome;
  std::span<double> shoulder_angle_rad = {};
  std::span<double> elbow_angle_rad = {};
  std::span<double> miss_distance = {};
  std::span<double> end_x = {};
  std::span<double> end_y = {};
  // Solution2::stretch_factor and Solution2::soften_distance.
  std::span<double> stretch_factor = {};
  std::span<double> soften_distance = {};
};

// Solves one limb for many targets: entry i of each output is SolveTwoBone's
// answer for (target_x[i], target_y[i]). Same preconditions as SolveTwoBone,
// for every target; in addition outcome and every non-empty span have
// target_x.size() elements.
// With limits, stretch and soften off this runs the vectorised kernel
// (batch_kernel.h, equal to SolveTwoBone within ~1e-15 relative); with any of
// them on it calls SolveTwoBone per target (bit-identical to it).
void SolveTwoBoneBatch(const Limb2& limb, std::span<const double> target_x,
                       std::span<const double> target_y,
                       const SolveOptions& options, const BatchOutput& output);

}  // namespace ik

#endif  // IK_SOLVER_TWO_BONE_SOLVER_H_
