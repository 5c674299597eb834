// Forward kinematics of the planar two-bone limb.
#include "ik/forward_kinematics.h"

#include <cmath>

namespace ik {

Pose2 ForwardKinematics(const Limb2& limb, double shoulder_angle_rad,
                        double elbow_angle_rad) {
  const double lower_angle_rad = shoulder_angle_rad + elbow_angle_rad;
  const double upper_dx = limb.upper_length * std::cos(shoulder_angle_rad);
  const double upper_dy = limb.upper_length * std::sin(shoulder_angle_rad);
  const double lower_dx = limb.lower_length * std::cos(lower_angle_rad);
  const double lower_dy = limb.lower_length * std::sin(lower_angle_rad);
  Pose2 pose;
  pose.shoulder_angle_rad = shoulder_angle_rad;
  pose.elbow_angle_rad = elbow_angle_rad;
  pose.elbow = {limb.root.x + upper_dx, limb.root.y + upper_dy};
  pose.end = {limb.root.x + (upper_dx + lower_dx),
              limb.root.y + (upper_dy + lower_dy)};
  return pose;
}

}  // namespace ik
