#include "ik/joint_limits.h"

#include <cmath>
#include <numbers>
#include <random>

#include "gtest/gtest.h"
#include "ik/forward_kinematics.h"
#include "ik/two_bone_solver.h"
#include "solver/solver_test_util.h"

namespace ik {
namespace {

constexpr double kPi = std::numbers::pi;

Pose2 Angles(double shoulder_rad, double elbow_rad) {
  Pose2 pose;
  pose.shoulder_angle_rad = shoulder_rad;
  pose.elbow_angle_rad = elbow_rad;
  return pose;
}

struct SatisfiesCase {
  JointLimits limits;
  double shoulder_rad;
  double elbow_rad;
  bool expected;
};

class SatisfiesLimitsTest : public ::testing::TestWithParam<SatisfiesCase> {};

TEST_P(SatisfiesLimitsTest, Cases) {
  const SatisfiesCase c = GetParam();
  EXPECT_EQ(SatisfiesLimits(c.limits, Angles(c.shoulder_rad, c.elbow_rad)),
            c.expected);
}

constexpr JointLimits kBox{-0.5, 1.0, 0.2, 2.0};
constexpr JointLimits kFullCircle{-kPi, kPi, -kPi, kPi};

INSTANTIATE_TEST_SUITE_P(
    Cases, SatisfiesLimitsTest,
    ::testing::Values(
        SatisfiesCase{kBox, 0.0, 1.0, true},
        SatisfiesCase{kBox, -0.5, 0.2, true},  // both on their minimum
        SatisfiesCase{kBox, 1.0, 2.0, true},   // both on their maximum
        SatisfiesCase{kBox, -0.5 - 0.5e-12, 1.0, true},  // within the slack
        SatisfiesCase{kBox, 1.0 + 0.5e-12, 1.0, true},
        SatisfiesCase{kBox, 0.0, 2.0 + 0.5e-12, true},
        SatisfiesCase{kBox, -0.5 - 2e-12, 1.0, false},  // beyond the slack
        SatisfiesCase{kBox, 0.0, 0.2 - 2e-12, false},
        SatisfiesCase{kBox, 1.1, 1.0, false},
        SatisfiesCase{kBox, 0.0, 2.1, false},
        SatisfiesCase{kBox, 0.0, -1.0, false},
        // Shoulder angles are directions: +pi is -pi.
        SatisfiesCase{{-kPi, -3.0, 0.0, 0.0}, kPi, 0.0, true},
        SatisfiesCase{{3.0, kPi, 0.0, 0.0}, -kPi, 0.0, true},
        SatisfiesCase{{-kPi, -3.0, 0.0, 0.0}, 3.0, 0.0, false},
        // Elbow angles are not: +pi (positive fold) is outside [-pi, -3].
        SatisfiesCase{{-1.0, 1.0, -kPi, -3.0}, 0.0, kPi, false},
        SatisfiesCase{{-1.0, 1.0, -kPi, -3.0}, 0.0, -kPi, true},
        SatisfiesCase{kFullCircle, kPi, kPi, true},
        SatisfiesCase{kFullCircle, -2.0, -kPi, true}));

void ExpectClosest(const Limb2& limb, Vec2 target, const JointLimits& limits) {
  const Pose2 pose = ClosestPoseWithinLimits(limb, target, limits);
  const double total = limb.upper_length + limb.lower_length;
  EXPECT_TRUE(SatisfiesLimits(limits, pose))
      << pose.shoulder_angle_rad << " " << pose.elbow_angle_rad;
  EXPECT_GT(pose.shoulder_angle_rad, -kPi);
  EXPECT_LE(pose.shoulder_angle_rad, kPi);
  const Pose2 fk =
      ForwardKinematics(limb, pose.shoulder_angle_rad, pose.elbow_angle_rad);
  EXPECT_EQ(fk.end.x, pose.end.x);
  EXPECT_EQ(fk.end.y, pose.end.y);
  const double miss = Distance(pose.end, target);
  EXPECT_LE(miss, GridMinimum(limb, target, limits, 300) + 1e-9 * total)
      << "target (" << target.x << ", " << target.y << ")";
}

TEST(ClosestPoseWithinLimitsTest, NoWorseThanADenseGridOverRandomBoxes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-4.0, 4.0);
  std::uniform_real_distribution<double> length(0.2, 2.0);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Limb2 limb{
        {coordinate(rng) / 4, coordinate(rng) / 4}, length(rng), length(rng)};
    const JointLimits limits = RandomLimits(rng);
    const Vec2 target{coordinate(rng), coordinate(rng)};
    // The precondition: no unconstrained answer inside the box.
    const Solution2 free = SolveTwoBone(limb, target, {});
    if (SatisfiesLimits(limits, free.pose) ||
        (free.has_other_pose && SatisfiesLimits(limits, free.other_pose))) {
      continue;
    }
    ExpectClosest(limb, target, limits);
    ++checked;
  }
  EXPECT_GE(checked, 40);
}

struct ClosestCase {
  Limb2 limb;
  Vec2 target;
  JointLimits limits;
};

class ClosestPoseEdgeTest : public ::testing::TestWithParam<ClosestCase> {};

TEST_P(ClosestPoseEdgeTest, NoWorseThanADenseGrid) {
  const ClosestCase c = GetParam();
  ExpectClosest(c.limb, c.target, c.limits);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ClosestPoseEdgeTest,
    ::testing::Values(
        // A single allowed pose (a point box).
        ClosestCase{{{0, 0}, 1, 1}, {1, 1}, {0.3, 0.3, 0.5, 0.5}},
        // Target at the root, equal and unequal bones.
        ClosestCase{{{0, 0}, 1, 1}, {0, 0}, {0.5, 1.0, 0.0, 2.0}},
        ClosestCase{{{0, 0}, 2, 1}, {0, 0}, {0.5, 1.0, -kPi, kPi}},
        // Target at the elbow of an edge (any elbow angle is as good).
        ClosestCase{{{0, 0}, 1, 1}, {1, 0}, {0.0, 0.0, 0.5, 1.0}},
        // Too far, too close; the whole circle of shoulder angles.
        ClosestCase{{{0, 0}, 1, 1}, {-5, 0.1}, {-1.0, 1.0, -0.5, 0.5}},
        ClosestCase{{{0, 0}, 2, 1}, {0.3, 0.2}, {-kPi, kPi, -3.0, 3.0}},
        ClosestCase{{{0, 0}, 1, 1}, {-1.5, -0.1}, {-kPi, kPi, 0.0, 0.0}},
        ClosestCase{{{1, 2}, 3, 1}, {-3, 2}, {-kPi, -2.0, 1.0, kPi}}));

}  // namespace
}  // namespace ik
