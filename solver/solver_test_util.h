// Test support for the solver's own tests (not installed): the distance of
// two points, random joint limits and the brute-force reference for a
// joint-limited answer.
#ifndef IK_SOLVER_SOLVER_TEST_UTIL_H_
#define IK_SOLVER_SOLVER_TEST_UTIL_H_

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <utility>

#include "ik/forward_kinematics.h"
#include "ik/joint_limits.h"
#include "ik/types.h"

// In namespace ik, like the solver the tests are beside (test-only names).
namespace ik {

inline double Distance(Vec2 a, Vec2 b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

// The smallest |end - target| over a grid of (steps + 1)^2 poses spanning the
// box of `limits` (edges included): what a closest pose within the limits must
// be no worse than (up to rounding).
inline double GridMinimum(const Limb2& limb, Vec2 target,
                          const JointLimits& limits, int steps) {
  double best = INFINITY;
  for (int i = 0; i <= steps; ++i) {
    const double a =
        limits.shoulder_min_rad +
        (limits.shoulder_max_rad - limits.shoulder_min_rad) * i / steps;
    for (int j = 0; j <= steps; ++j) {
      const double b =
          limits.elbow_min_rad +
          (limits.elbow_max_rad - limits.elbow_min_rad) * j / steps;
      best =
          std::min(best, Distance(ForwardKinematics(limb, a, b).end, target));
    }
  }
  return best;
}

// A box of joint limits whose four bounds are drawn uniformly from
// [-pi, pi] (shoulder min, max, then elbow min, max, each pair swapped into
// order).
inline JointLimits RandomLimits(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-std::numbers::pi,
                                               std::numbers::pi);
  double a1 = angle(rng), a2 = angle(rng), b1 = angle(rng), b2 = angle(rng);
  if (a1 > a2) std::swap(a1, a2);
  if (b1 > b2) std::swap(b1, b2);
  return {a1, a2, b1, b2};
}

}  // namespace ik

#endif  // IK_SOLVER_SOLVER_TEST_UTIL_H_
