// Analytic inverse kinematics of the spatial two-bone limb with a pole.
//
// The spatial problem is reduced to the planar one (two_bone_solver.h) in the
// bend plane through the root, the target and the pole: the planar solver
// poses the limb in that plane and the answer is mapped back. Same outcome
// table and closest-pose rules as the planar limb; kLimited only with
// elbow_limits. Pure
// functions: no I/O, no globals, no allocation, thread-safe.
//
// Example:
//   ik::Limb3 arm{.root = {0, 0, 0}, .upper_length = 104, .lower_length = 185};
//   ik::Solution3 s = ik::SolveTwoBone3(arm, {150, 160, 0}, {0, 0, 100}, {});
//   if (ik::IsReached(s.outcome)) Use(s.elbow, s.elbow_angle_rad);
//
// The bend plane (u, w), orthonormal, in the caller's right-handed frame:
//   u  the unit direction root -> target (root -> end for every answer but
//      kTargetAtRoot, see below);
//   w  the unit direction perpendicular to u toward the pole: the component
//      of (pole - root) perpendicular to u, normalised.
// The elbow lies at root + a * u + b * w with b >= 0 (the pole's side), the
// end on the u axis; bend_normal = u x w.
//
// Degenerate pole. With p = unit(pole - root), the pole gives no plane when
//   |p - (p . u) u| <= kPoleLineThreshold      (the sine of the angle between
//                                               pole - root and target - root)
// or pole == root. That covers a pole on the root-target line, at the root
// and at the target. Then w is the fallback axis: the component of world +z
// perpendicular to u, normalised; when that is itself degenerate
// (|z - (z . u) u| <= kPoleLineThreshold, u along +-z) the component of
// world +x instead. The rule is a function of u alone, so a degenerate pole
// anywhere on the line gives one answer. A pole sweeping around the line (at
// any distance above the threshold) moves the elbow continuously, by at most
// upper_length * (the sweep angle); a pole passing *through* the line swaps
// sides, as it must: the elbow follows the pole. Near the line the plane is
// ill-conditioned: the elbow's distance from the exact plane through the
// (rounded) root, target and pole is bounded by about
// upper_length * 4 * 2.2e-16 / sin(angle), at most ~1e-9 * upper_length just
// above the threshold (which is why the threshold is 1e-6, not smaller).
//
// Target at the root (d <= tolerance): u is undefined, so the limb folds with
// the upper bone along p (along world +x when pole == root) and w is the
// fallback axis for that direction; bend_normal then uses u = the direction
// root -> end (p, or -p when the lower bone is longer; p when the bones are
// equal and the end is at the root).
#ifndef IK_SOLVER_TWO_BONE_3D_H_
#define IK_SOLVER_TWO_BONE_3D_H_

#include <numbers>
#include <optional>
#include <span>

#include "ik/reach_shaping.h"
#include "ik/two_bone_solver.h"
#include "ik/types.h"

namespace ik {

// A point or direction in space, limb units, right-handed frame.
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// The upper bone runs root -> elbow, the lower bone elbow -> end effector.
struct Limb3 {
  Vec3 root;
  double upper_length = 1.0;
  double lower_length = 1.0;
};

// Relative threshold of the degenerate-pole rule (see the file comment): the
// sine of the angle between pole - root and target - root at or below which
// the pole is treated as on the line.
inline constexpr double kPoleLineThreshold = 1e-6;

// The interior bend's range, radians, 0 <= min_angle_rad <= max_angle_rad
// <= pi (0 straight, pi folded): bounds on an answer's elbow_angle_rad.
struct HingeLimits {
  double min_angle_rad = 0.0;
  double max_angle_rad = std::numbers::pi;
};

struct Solve3Options {
  // Absolute distance in limb units, >= 0. 0 selects
  // kDefaultRelativeTolerance * (upper_length + lower_length).
  double tolerance = 0.0;
  // Off by default. When enabled and d > s + tol (s = upper + lower), both
  // bones scale by k = StretchFactor(...) and the limb points straight at the
  // target: kReachedSingular when d <= k * s + tol, else kTooFar.
  StretchOptions stretch;
  // Soft IK, in [0, 1]; 0 = off. The solver aims at the softened target on
  // the root -> target ray at SoftenedDistance(soften, d, s) from the root;
  // the outcome is that of the softened target. Not combined with stretch
  // (the service rejects both; here soften wins when both are given).
  double soften = 0.0;
  // Bounds on the bend (elbow_angle_rad); unset = none. When set, stretch
  // and soften are ignored (the service refuses the combinations). The bend
  // fixes the distance root -> end, so the limits allow the distances
  // [D(max_angle_rad), D(min_angle_rad)], D the law of cosines. A table
  // pose whose bend is within the limits (to kLimitSlackRad) is kept as it
  // is; when it is farther than tolerance outside them the answer is the
  // pose at the nearest allowed distance, end on the root -> target ray
  // (the pole's direction at the root), as kLimited; a pose within
  // tolerance of a limit is moved onto it and keeps its outcome, so a
  // target reached exactly at a limit is kReached.
  std::optional<HingeLimits> elbow_limits = std::nullopt;
};

struct Solution3 {
  Outcome outcome = Outcome::kReached;
  // Positions in the caller's frame, limb units.
  Vec3 elbow;
  Vec3 end;
  // Interior bend, radians in [0, pi]: 0 = straight, pi = folded back.
  double elbow_angle_rad = 0.0;
  // Unit normal of the bend plane, u x w (see the file comment).
  Vec3 bend_normal;
  // |end - target|, limb units (includes soften_distance).
  double miss_distance = 0.0;
  // How much stretch scaled the bones, >= 1; 1 when not stretched.
  double stretch_factor = 1.0;
  // |target - softened target|, limb units; 0 when soften is off or not in
  // effect.
  double soften_distance = 0.0;
};

// Solves the limb for `target` with the elbow toward `pole` (both in the
// limb's frame and unit).
//
// Preconditions (the service validates them): lengths finite and in
// (0, kMaxMagnitude]; coordinates and tolerance finite with magnitude <=
// kMaxMagnitude; tolerance >= 0; stretch.max_ratio finite and >= 1 when
// enabled; soften in [0, 1]; elbow_limits, when set, with
// 0 <= min_angle_rad <= max_angle_rad <= pi.
//
// Returns, by outcome (d = |target - root|, s, f and tol as in Outcome):
//   kReached:         the law-of-cosines pose in the bend plane, elbow on the
//                     pole's side; end on the target up to rounding.
//   kReachedSingular: straight toward the target (elbow angle 0) or folded
//                     (pi), whichever boundary d is nearer; or stretched.
//   kTooFar:          straight toward the target; miss = d - s (d - k s).
//   kTooClose:        folded, end on the ray root -> target at distance f.
//   kTargetAtRoot:    folded along the pole direction (see file comment).
//   kLimited:         elbow_limits exclude the pose above (see
//                     Solve3Options::elbow_limits).
// Never returns NaN or infinity; bone lengths are preserved (scaled by
// stretch_factor when stretched) to rounding.
Solution3 SolveTwoBone3(const Limb3& limb, Vec3 target, Vec3 pole,
                        const Solve3Options& options);

// Packed inputs of SolveTwoBone3Batch: target i is (x[i], y[i], z[i]).
struct Batch3Points {
  std::span<const double> x;
  std::span<const double> y;
  std::span<const double> z;
};

// Packed answers of SolveTwoBone3Batch. outcome has the batch's size; every
// other span is either of the batch's size or empty (not written).
struct Batch3Output {
  std::span<Outcome> outcome;
  std::span<double> elbow_x = {};
  std::span<double> elbow_y = {};
  std::span<double> elbow_z = {};
  std::span<double> end_x = {};
  std::span<double> end_y = {};
  std::span<double> end_z = {};
  std::span<double> elbow_angle_rad = {};
  std::span<double> miss_distance = {};
  std::span<double> stretch_factor = {};
  std::span<double> soften_distance = {};
};

// Solves one limb for many targets: entry i of each output is SolveTwoBone3's
// answer for target i and pole i of `poles`, or `pole` when `poles` is empty
// (its spans all empty). Same preconditions as SolveTwoBone3 for every
// target and pole; non-empty spans all have targets.x.size() elements.
void SolveTwoBone3Batch(const Limb3& limb, const Batch3Points& targets,
                        Vec3 pole, const Batch3Points& poles,
                        const Solve3Options& options,
                        const Batch3Output& output);

}  // namespace ik

#endif  // IK_SOLVER_TWO_BONE_3D_H_
