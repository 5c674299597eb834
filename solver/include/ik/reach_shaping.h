// Stretch and soft IK: how far the end may reach, as a function of the
// target's distance. Both act only on the distance from the root along the
// root -> target ray, so the planar and the spatial solver share them.
//
// Units: limb units throughout. All functions are pure and never return NaN
// for finite, non-negative inputs within kMaxMagnitude.
#ifndef IK_SOLVER_REACH_SHAPING_H_
#define IK_SOLVER_REACH_SHAPING_H_

namespace ik {

// Stretch as in Unreal's TwoBoneIK. When the target is beyond reach
// (distance > total_length + tolerance), both bones scale by
//   factor = min(distance / total_length, max_ratio)
// and the limb points straight at the target. Off (enabled = false or
// max_ratio == 1) means rigid bones.
struct StretchOptions {
  bool enabled = false;
  // The most the total length may grow; finite, >= 1.
  double max_ratio = 1.0;
};

// The bone scale for a target `distance` from the root: 1 unless stretch is
// enabled and distance > total_length + tolerance, then
// min(distance / total_length, max_ratio). Preconditions: total_length > 0,
// distance >= 0, tolerance >= 0, max_ratio >= 1.
double StretchFactor(const StretchOptions& stretch, double distance,
                     double total_length, double tolerance);

// Soft IK (ozz-animation's IKTwoBoneJob::soften, Andy Tingle's soft IK): with
// s = total_length, da = soften * s and ds = s - da, the distance the solver
// aims at is
//   d                                  for d <= ds (or soften == 0)
//   ds + da * (1 - exp(-(d - ds) / da)) for d > ds
// The curve is continuous with slope 1 at ds and approaches s but never
// reaches it, so the limb never snaps straight (ozz uses a rational
// approximation of the same exponential). Preconditions: soften in [0, 1],
// distance >= 0, total_length > 0. Returns a value in [0, min(d, s)].
double SoftenedDistance(double soften, double distance, double total_length);

}  // namespace ik

#endif  // IK_SOLVER_REACH_SHAPING_H_
