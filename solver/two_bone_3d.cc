// Spatial two-bone IK: the bend plane from the pole (or the fallback axis),
// then the planar solver in that plane; see two_bone_3d.h for the rules.
#include "ik/two_bone_3d.h"

#include <algorithm>
#include <cmath>

#include "solver/batch_kernel.h"
#include "solver/vec3_math.h"

namespace ik {
namespace {

using internal::Add;
using internal::Cross;
using internal::Dot;
using internal::MaxAbs;
using internal::Norm;
using internal::Scale;
using internal::Sub;
using internal::Unit;

// The unit component of `direction` (unit) perpendicular to `u` (unit), or
// false when they are within kPoleLineThreshold of parallel.
bool PerpendicularUnit(Vec3 direction, Vec3 u, Vec3* w) {
  return internal::PerpendicularUnit(direction, u, kPoleLineThreshold, w);
}

// The fallback bend direction for `u`: world +z perpendicular to u, or world
// +x when u is (within the threshold) along +-z.
Vec3 FallbackAxis(Vec3 u) {
  Vec3 w;
  if (PerpendicularUnit({0.0, 0.0, 1.0}, u, &w)) return w;
  PerpendicularUnit({1.0, 0.0, 0.0}, u, &w);  // cannot fail: u is near +-z
  return w;
}

// The bend direction for a target direction `u` and the pole.
Vec3 BendDirection(Vec3 u, Vec3 root, Vec3 pole) {
  const Vec3 to_pole = Sub(pole, root);
  Vec3 w;
  if (MaxAbs(to_pole) > 0.0 && PerpendicularUnit(Unit(to_pole), u, &w)) {
    return w;
  }
  return FallbackAxis(u);
}

// root + a * u + b * w, offsets summed before the root is added.
Vec3 InPlane(Vec3 root, Vec3 u, Vec3 w, double a, double b) {
  return Add(root, Add(Scale(u, a), Scale(w, b)));
}

}  // namespace

Solution3 SolveTwoBone3(const Limb3& limb, Vec3 target, Vec3 pole,
                        const Solve3Options& options) {
  const Limb2 planar_limb{{0.0, 0.0}, limb.upper_length, limb.lower_length};
  const double tolerance = EffectiveTolerance(planar_limb, options.tolerance);
  const Vec3 to_target = Sub(target, limb.root);
  const double distance = Norm(to_target);
  const double sum = limb.upper_length + limb.lower_length;
  Solution3 solution;

  // The bend plane: u along the target (or the pole, at the root), w toward
  // the pole's side; u_end is the direction root -> end for bend_normal.
  Vec3 u, w, u_end;
  double aim = distance;  // distance from the root the planar solver aims at
  if (distance <= tolerance) {
    const Vec3 to_pole = Sub(pole, limb.root);
    u = MaxAbs(to_pole) > 0.0 ? Unit(to_pole) : Vec3{1.0, 0.0, 0.0};
    w = FallbackAxis(u);
    u_end = limb.upper_length >= limb.lower_length ? u : Scale(u, -1.0);
    if (!options.elbow_limits && options.soften > 0.0) {
      // As the planar solver: the softened aim (still at the root) and how
      // far short of the target it is.
      aim = SoftenedDistance(options.soften, distance, sum);
      solution.soften_distance = distance - aim;
    }
  } else {
    u = Unit(to_target);
    w = BendDirection(u, limb.root, pole);
    u_end = u;
    if (options.elbow_limits) {
      // Limits: neither soften nor stretch (see Solve3Options).
    } else if (options.soften > 0.0) {
      aim = SoftenedDistance(options.soften, distance, sum);
      solution.soften_distance = distance - aim;
    } else if (options.stretch.enabled && distance > sum + tolerance) {
      const double k = StretchFactor(options.stretch, distance, sum, tolerance);
      const double upper = k * limb.upper_length;
      const double reach = upper + k * limb.lower_length;
      solution.outcome = distance - reach <= tolerance
                             ? Outcome::kReachedSingular
                             : Outcome::kTooFar;
      solution.elbow = InPlane(limb.root, u, w, upper, 0.0);
      solution.end = InPlane(limb.root, u, w, reach, 0.0);
      solution.elbow_angle_rad = 0.0;
      solution.bend_normal = Cross(u, w);
      solution.miss_distance = Norm(Sub(solution.end, target));
      solution.stretch_factor = k;
      return solution;
    }
  }

  // In the plane: u is +x, w is +y. A negative planar bend puts the elbow
  // counter-clockwise of the target line, i.e. at y >= 0: the pole's side.
  const SolveOptions planar_options{.bend = Bend::kNegative,
                                    .tolerance = tolerance};
  Solution2 planar = SolveTwoBone(planar_limb, {aim, 0.0}, planar_options);
  Outcome outcome = planar.outcome;
  Vec2 elbow = planar.pose.elbow, end = planar.pose.end;
  double bend_rad = std::abs(planar.pose.elbow_angle_rad);
  if (options.elbow_limits &&
      !(bend_rad >= options.elbow_limits->min_angle_rad - kLimitSlackRad &&
        bend_rad <= options.elbow_limits->max_angle_rad + kLimitSlackRad)) {
    // The bend fixes the distance root -> end, so the closest allowed pose
    // is the one at the nearest limit. It is built from that bend (not by
    // solving for its distance, which a large tolerance would snap to the
    // straight or folded pose): the end on +u at the bend's distance, the
    // elbow on the pole's side.
    const double upper = limb.upper_length, lower = limb.lower_length;
    const double limit_rad =
        std::min(std::max(bend_rad, options.elbow_limits->min_angle_rad),
                 options.elbow_limits->max_angle_rad);
    const double reach = internal::DistanceAtBend(upper, lower, limit_rad);
    const double shoulder_rad = std::atan2(lower * std::sin(limit_rad),
                                           upper + lower * std::cos(limit_rad));
    const double posed = std::hypot(end.x, end.y);
    if (std::abs(reach - posed) > tolerance) outcome = Outcome::kLimited;
    elbow = {upper * std::cos(shoulder_rad), upper * std::sin(shoulder_rad)};
    end = {reach, 0.0};
    bend_rad = limit_rad;
    u_end = u;  // the end is now at +reach along u
  }
  solution.outcome = outcome;
  solution.elbow = InPlane(limb.root, u, w, elbow.x, elbow.y);
  solution.end = InPlane(limb.root, u, w, end.x, end.y);
  solution.elbow_angle_rad = bend_rad;
  solution.bend_normal = Cross(u_end, w);
  solution.miss_distance = Norm(Sub(solution.end, target));
  return solution;
}

void SolveTwoBone3Batch(const Limb3& limb, const Batch3Points& targets,
                        Vec3 pole, const Batch3Points& poles,
                        const Solve3Options& options,
                        const Batch3Output& output) {
  const bool per_target_poles = !poles.x.empty();
  for (std::size_t i = 0; i < targets.x.size(); ++i) {
    const Vec3 pole_i =
        per_target_poles ? Vec3{poles.x[i], poles.y[i], poles.z[i]} : pole;
    const Solution3 s = SolveTwoBone3(
        limb, {targets.x[i], targets.y[i], targets.z[i]}, pole_i, options);
    output.outcome[i] = s.outcome;
    internal::StoreIfWanted(output.elbow_x, i, s.elbow.x);
    internal::StoreIfWanted(output.elbow_y, i, s.elbow.y);
    internal::StoreIfWanted(output.elbow_z, i, s.elbow.z);
    internal::StoreIfWanted(output.end_x, i, s.end.x);
    internal::StoreIfWanted(output.end_y, i, s.end.y);
    internal::StoreIfWanted(output.end_z, i, s.end.z);
    internal::StoreIfWanted(output.elbow_angle_rad, i, s.elbow_angle_rad);
    internal::StoreIfWanted(output.miss_distance, i, s.miss_distance);
    internal::StoreIfWanted(output.stretch_factor, i, s.stretch_factor);
    internal::StoreIfWanted(output.soften_distance, i, s.soften_distance);
  }
}

}  // namespace ik
