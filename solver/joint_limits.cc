// Joint limits and the closest limit-respecting pose; see joint_limits.h.
#include "ik/joint_limits.h"

#include <array>
#include <cmath>
#include <numbers>

#include "ik/forward_kinematics.h"

namespace ik {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool Within(double angle_rad, double min_rad, double max_rad) {
  return angle_rad >= min_rad - kLimitSlackRad &&
         angle_rad <= max_rad + kLimitSlackRad;
}

// `angle_rad` shifted by a multiple of 2 pi into [min_rad, min_rad + 2 pi).
double ShiftFrom(double angle_rad, double min_rad) {
  const double shifted =
      angle_rad - kTwoPi * std::floor((angle_rad - min_rad) / kTwoPi);
  // Rounding may land a hair outside [min, min + 2 pi): take it back in.
  if (shifted < min_rad) return shifted + kTwoPi;
  if (shifted >= min_rad + kTwoPi) return shifted - kTwoPi;
  return shifted;
}

// (-pi, pi] for any angle in [-3 pi, 3 pi).
double Wrap(double angle_rad) {
  if (angle_rad > kPi) return angle_rad - kTwoPi;
  if (angle_rad <= -kPi) return angle_rad + kTwoPi;
  return angle_rad;
}

}  // namespace

bool SatisfiesLimits(const JointLimits& limits, const Pose2& pose) {
  const double shoulder = pose.shoulder_angle_rad;
  const bool shoulder_ok =
      Within(shoulder, limits.shoulder_min_rad, limits.shoulder_max_rad) ||
      Within(shoulder - kTwoPi, limits.shoulder_min_rad,
             limits.shoulder_max_rad) ||
      Within(shoulder + kTwoPi, limits.shoulder_min_rad,
             limits.shoulder_max_rad);
  return shoulder_ok && Within(pose.elbow_angle_rad, limits.elbow_min_rad,
                               limits.elbow_max_rad);
}

Pose2 ClosestPoseWithinLimits(const Limb2& limb, Vec2 target,
                              const JointLimits& limits) {
  const double a_min = limits.shoulder_min_rad, a_max = limits.shoulder_max_rad;
  const double b_min = limits.elbow_min_rad, b_max = limits.elbow_max_rad;
  const double target_rad =
      std::atan2(target.y - limb.root.y, target.x - limb.root.x);

  // Candidates (shoulder, elbow): the corners first, then the best interior
  // point of each edge when it lies inside the edge.
  std::array<std::array<double, 2>, 8> candidates;
  int count = 0;
  for (double a : {a_min, a_max}) {
    for (double b : {b_min, b_max}) candidates[count++] = {a, b};
  }
  // Edges of fixed elbow angle b: the end is root + R(a) (u + l cos b,
  // l sin b), so the best a points that vector at the target.
  for (double b : {b_min, b_max}) {
    const double vx = limb.upper_length + limb.lower_length * std::cos(b);
    const double vy = limb.lower_length * std::sin(b);
    const double best = ShiftFrom(target_rad - std::atan2(vy, vx), a_min);
    if (best <= a_max) candidates[count++] = {best, b};
  }
  // Edges of fixed shoulder angle a: the lower bone turns about the elbow,
  // so the best b points it from the elbow at the target.
  for (double a : {a_min, a_max}) {
    const Vec2 elbow = ForwardKinematics(limb, a, 0.0).elbow;
    const double best = ShiftFrom(
        std::atan2(target.y - elbow.y, target.x - elbow.x) - a, b_min);
    if (best <= b_max) candidates[count++] = {a, best};
  }

  Pose2 best_pose;
  double best_distance = 0.0;
  for (int i = 0; i < count; ++i) {
    const Pose2 pose =
        ForwardKinematics(limb, Wrap(candidates[i][0]), candidates[i][1]);
    const double distance =
        std::hypot(pose.end.x - target.x, pose.end.y - target.y);
    if (i == 0 || distance < best_distance) {
      best_pose = pose;
      best_distance = distance;
    }
  }
  return best_pose;
}

}  // namespace ik
