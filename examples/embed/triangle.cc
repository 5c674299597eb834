// Solves the classic tutorial triangle in process with the ikd solver: upper
// bone 104, lower bone 185, target 225 from the root. Prints the angles in
// degrees.
#include <cstdio>
#include <numbers>
#include <string>

#include "ik/two_bone_solver.h"

int main() {
  const ik::Limb2 arm{.root = {0, 0}, .upper_length = 104, .lower_length = 185};
  const ik::Solution2 solution = ik::SolveTwoBone(arm, {225, 0}, {});
  if (!ik::IsReached(solution.outcome)) {
    std::fprintf(stderr, "triangle: target not reached (%s)\n",
                 std::string(ik::OutcomeName(solution.outcome)).c_str());
    return 1;
  }
  constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;
  // The solver's angles: the shoulder from +x, the elbow relative to the
  // upper bone (counter-clockwise positive).
  const double shoulder_deg =
      solution.pose.shoulder_angle_rad * kDegreesPerRadian;
  const double elbow_deg = solution.pose.elbow_angle_rad * kDegreesPerRadian;
  std::printf("ikd %s\n", IKD_VERSION);
  std::printf("shoulder_angle_deg %.4f\n", shoulder_deg);
  std::printf("elbow_angle_deg %.4f\n", elbow_deg);
  // The triangle's interior angles, as the tutorial quotes them: at the root
  // (between the upper bone and the target line) and at the elbow.
  std::printf("root_interior_deg %.4f\n",
              shoulder_deg < 0 ? -shoulder_deg : shoulder_deg);
  std::printf("elbow_interior_deg %.4f\n", 180.0 - elbow_deg);
  return 0;
}
