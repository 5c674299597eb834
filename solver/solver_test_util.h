// Test support for the solver's own tests (not installed): the distance of
// two points and the brute-force reference for a joint-limited answer.
#ifndef IK_SOLVER_SOLVER_TEST_UTIL_H_
#define IK_SOLVER_SOLVER_TEST_UTIL_H_

#include <algorithm>
#include <cmath>

#include "ik/forward_kinematics.h"
#include "ik/joint_limits.h"
#include "ik/types.h"

namespace ik::testing {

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

}  // namespace ik::testing

#endif  // IK_SOLVER_SOLVER_TEST_UTIL_H_
