#include "ik/forward_kinematics.h"

#include <cmath>
#include <numbers>

#include "gtest/gtest.h"

namespace ik {
namespace {

constexpr double kTolerance = 1e-12;
constexpr double kPi = std::numbers::pi;

TEST(ForwardKinematicsTest, StraightAlongX) {
  const Pose2 pose = ForwardKinematics({{1, 2}, 3, 4}, 0.0, 0.0);
  EXPECT_NEAR(pose.elbow.x, 4.0, kTolerance);
  EXPECT_NEAR(pose.elbow.y, 2.0, kTolerance);
  EXPECT_NEAR(pose.end.x, 8.0, kTolerance);
  EXPECT_NEAR(pose.end.y, 2.0, kTolerance);
}

TEST(ForwardKinematicsTest, RightAngleElbowTurnsCounterClockwise) {
  const Pose2 pose = ForwardKinematics({{0, 0}, 1, 1}, 0.0, kPi / 2);
  EXPECT_NEAR(pose.end.x, 1.0, kTolerance);
  EXPECT_NEAR(pose.end.y, 1.0, kTolerance);
}

TEST(ForwardKinematicsTest, FoldedBackEndsAtLengthDifference) {
  const Pose2 pose = ForwardKinematics({{0, 0}, 3, 1}, kPi / 2, -kPi);
  EXPECT_NEAR(pose.end.x, 0.0, kTolerance);
  EXPECT_NEAR(pose.end.y, 2.0, kTolerance);
  EXPECT_EQ(pose.shoulder_angle_rad, kPi / 2);
  EXPECT_EQ(pose.elbow_angle_rad, -kPi);
}

}  // namespace
}  // namespace ik
