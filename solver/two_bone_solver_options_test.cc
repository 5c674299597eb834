// SolveTwoBone's and SolveTwoBoneBatch's options: joint limits, stretch and
// soften (two_bone_solver.h).
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "ik/forward_kinematics.h"
#include "ik/joint_limits.h"
#include "ik/reach_shaping.h"
#include "ik/two_bone_solver.h"
#include "solver/solver_test_util.h"

namespace ik {
namespace {

constexpr double kPi = std::numbers::pi;

bool BitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool BitEqual(const Pose2& a, const Pose2& b) {
  return BitEqual(a.shoulder_angle_rad, b.shoulder_angle_rad) &&
         BitEqual(a.elbow_angle_rad, b.elbow_angle_rad) &&
         BitEqual(a.elbow.x, b.elbow.x) && BitEqual(a.elbow.y, b.elbow.y) &&
         BitEqual(a.end.x, b.end.x) && BitEqual(a.end.y, b.end.y);
}

// Every field of the two solutions has the same bits.
void ExpectBitIdentical(const Solution2& a, const Solution2& b) {
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_TRUE(BitEqual(a.pose, b.pose));
  EXPECT_TRUE(BitEqual(a.miss_distance, b.miss_distance));
  EXPECT_EQ(a.has_other_pose, b.has_other_pose);
  EXPECT_TRUE(BitEqual(a.other_pose, b.other_pose));
  EXPECT_TRUE(BitEqual(a.stretch_factor, b.stretch_factor));
  EXPECT_TRUE(BitEqual(a.soften_distance, b.soften_distance));
}

SolveOptions WithLimits(JointLimits limits, Bend bend = Bend::kPositive) {
  SolveOptions options;
  options.bend = bend;
  options.limits = limits;
  return options;
}

// A LIMITED answer: within the limits, consistent, and at least as close as
// every pose of a dense grid over the box.
constexpr int kGridSteps = 400;
void ExpectLimitedBest(const Limb2& limb, Vec2 target,
                       const JointLimits& limits, const Solution2& s) {
  EXPECT_EQ(s.outcome, Outcome::kLimited);
  EXPECT_FALSE(s.has_other_pose);
  EXPECT_TRUE(SatisfiesLimits(limits, s.pose));
  EXPECT_EQ(s.miss_distance, Distance(s.pose.end, target));
  EXPECT_LE(s.miss_distance,
            GridMinimum(limb, target, limits, kGridSteps) +
                1e-9 * (limb.upper_length + limb.lower_length));
  EXPECT_EQ(s.stretch_factor, 1.0);
  EXPECT_EQ(s.soften_distance, 0.0);
}

const Limb2 kLimb{{0.5, -0.25}, 2.0, 1.5};

// Limits 0.1 rad either side of each of `pose`'s angles: that pose is inside,
// its mirror (the other bend) is not.
JointLimits BoxAround(const Pose2& pose) {
  constexpr double kHalfWidthRad = 0.1;
  return {pose.shoulder_angle_rad - kHalfWidthRad,
          pose.shoulder_angle_rad + kHalfWidthRad,
          pose.elbow_angle_rad - kHalfWidthRad,
          pose.elbow_angle_rad + kHalfWidthRad};
}

// For each bend: the unlimited answer to a reachable target, and limits
// boxed around one of its two poses.
class LimitsAroundAPoseTest : public ::testing::TestWithParam<Bend> {
 protected:
  static constexpr Vec2 kTarget{2.0, 1.5};

  void SetUp() override {
    SolveOptions plain;
    plain.bend = GetParam();
    free_ = SolveTwoBone(kLimb, kTarget, plain);
    ASSERT_EQ(free_.outcome, Outcome::kReached);
  }

  Solution2 SolveWithin(const JointLimits& limits) const {
    return SolveTwoBone(kLimb, kTarget, WithLimits(limits, GetParam()));
  }

  Solution2 free_;
};

// Limits around the requested pose: the answer is unchanged (no other_pose).
TEST_P(LimitsAroundAPoseTest, AllowingTheRequestedPoseChangesNothing) {
  const Solution2 s = SolveWithin(BoxAround(free_.pose));
  EXPECT_EQ(s.outcome, Outcome::kReached);
  EXPECT_TRUE(BitEqual(s.pose, free_.pose));
  EXPECT_TRUE(BitEqual(s.miss_distance, free_.miss_distance));
  EXPECT_FALSE(s.has_other_pose);
}

TEST_P(LimitsAroundAPoseTest, OnlyTheMirrorAllowedGivesTheMirrorAsReached) {
  const Solution2 s = SolveWithin(BoxAround(free_.other_pose));
  EXPECT_EQ(s.outcome, Outcome::kReached);
  EXPECT_TRUE(BitEqual(s.pose, free_.other_pose));
  EXPECT_EQ(s.miss_distance, Distance(free_.other_pose.end, kTarget));
  EXPECT_LT(s.miss_distance, 1e-12);
  EXPECT_FALSE(s.has_other_pose);
}

INSTANTIATE_TEST_SUITE_P(Bends, LimitsAroundAPoseTest,
                         ::testing::Values(Bend::kPositive, Bend::kNegative),
                         [](const ::testing::TestParamInfo<Bend>& param_info) {
                           return param_info.param == Bend::kPositive
                                      ? "positive"
                                      : "negative";
                         });

TEST(JointLimitsSolveTest, LimitsExactlyTouchingTheSolutionReach) {
  const Vec2 target{2.0, 1.5};
  const Solution2 free = SolveTwoBone(kLimb, target, {});
  ASSERT_EQ(free.outcome, Outcome::kReached);
  const double a = free.pose.shoulder_angle_rad;
  const double b = free.pose.elbow_angle_rad;
  // Each bound in turn equals the solution's angle; then a point box.
  for (const JointLimits& limits :
       {JointLimits{a, a + 0.5, b - 0.5, b + 0.5},
        JointLimits{a - 0.5, a, b - 0.5, b + 0.5},
        JointLimits{a - 0.5, a + 0.5, b, b + 0.5},
        JointLimits{a - 0.5, a + 0.5, b - 0.5, b}, JointLimits{a, a, b, b}}) {
    const Solution2 s = SolveTwoBone(kLimb, target, WithLimits(limits));
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(BitEqual(s.pose, free.pose));
  }
}

TEST(JointLimitsSolveTest, LimitsExcludingBothBendsGiveTheClosestPose) {
  const Vec2 target{2.0, 1.5};
  const Solution2 free = SolveTwoBone(kLimb, target, {});
  ASSERT_EQ(free.outcome, Outcome::kReached);
  // Elbow bends forbidden beyond +-0.3: neither pose reaches.
  const JointLimits limits{-kPi, kPi, -0.3, 0.3};
  const Solution2 s = SolveTwoBone(kLimb, target, WithLimits(limits));
  ExpectLimitedBest(kLimb, target, limits, s);
  EXPECT_GT(s.miss_distance, 1e-3);
}

TEST(JointLimitsSolveTest, RandomTargetsAndBoxes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coordinate(-5.0, 5.0);
  for (int trial = 0; trial < 40; ++trial) {
    const JointLimits limits = RandomLimits(rng);
    const Vec2 target{coordinate(rng), coordinate(rng)};
    const Solution2 free = SolveTwoBone(kLimb, target, {});
    const Solution2 s = SolveTwoBone(kLimb, target, WithLimits(limits));
    EXPECT_TRUE(SatisfiesLimits(limits, s.pose));
    if (SatisfiesLimits(limits, free.pose)) {
      EXPECT_EQ(s.outcome, free.outcome);
      EXPECT_TRUE(BitEqual(s.pose, free.pose));
    } else if (free.outcome == Outcome::kReached &&
               SatisfiesLimits(limits, free.other_pose)) {
      EXPECT_EQ(s.outcome, Outcome::kReached);
      EXPECT_TRUE(BitEqual(s.pose, free.other_pose));
    } else {
      ExpectLimitedBest(kLimb, target, limits, s);
    }
  }
}

TEST(JointLimitsSolveTest, TargetAtRoot) {
  const Vec2 target = kLimb.root;
  // Allowed: the folded pose along +x.
  const Solution2 allowed =
      SolveTwoBone(kLimb, target, WithLimits({-0.1, 0.1, 3.0, kPi}));
  EXPECT_EQ(allowed.outcome, Outcome::kTargetAtRoot);
  EXPECT_EQ(allowed.pose.shoulder_angle_rad, 0.0);
  // The reference direction excluded: folded elsewhere, as close.
  const JointLimits away{0.5, 1.0, -kPi, kPi};
  const Solution2 s = SolveTwoBone(kLimb, target, WithLimits(away));
  ExpectLimitedBest(kLimb, target, away, s);
  EXPECT_NEAR(s.miss_distance, 0.5, 1e-12);  // |upper - lower|
  // The fold excluded too.
  const JointLimits unfolded{0.5, 1.0, -2.0, 2.0};
  ExpectLimitedBest(kLimb, target, unfolded,
                    SolveTwoBone(kLimb, target, WithLimits(unfolded)));
}

TEST(JointLimitsSolveTest, TooFarAndTooClose) {
  // Too far, limits allowing the stretched pose: unchanged.
  const Vec2 far{10.0, 0.5};
  const Solution2 free_far = SolveTwoBone(kLimb, far, {});
  ASSERT_EQ(free_far.outcome, Outcome::kTooFar);
  const double a = free_far.pose.shoulder_angle_rad;
  const Solution2 far_allowed =
      SolveTwoBone(kLimb, far, WithLimits({a - 0.1, a + 0.1, -0.1, 0.1}));
  EXPECT_EQ(far_allowed.outcome, Outcome::kTooFar);
  EXPECT_TRUE(BitEqual(far_allowed.pose, free_far.pose));
  // Too far, straight limb forbidden.
  const JointLimits bent{-kPi, kPi, 0.5, 1.0};
  ExpectLimitedBest(kLimb, far, bent,
                    SolveTwoBone(kLimb, far, WithLimits(bent)));
  // Too close: folded with elbow +pi; the positive fold forbidden, the
  // negative one allowed: the same place, LIMITED, elbow -pi.
  const Vec2 close{0.6, -0.25};
  const Solution2 free_close = SolveTwoBone(kLimb, close, {});
  ASSERT_EQ(free_close.outcome, Outcome::kTooClose);
  EXPECT_EQ(free_close.pose.elbow_angle_rad, kPi);
  const JointLimits negative_fold{-kPi, kPi, -kPi, -3.0};
  const Solution2 s = SolveTwoBone(kLimb, close, WithLimits(negative_fold));
  ExpectLimitedBest(kLimb, close, negative_fold, s);
  EXPECT_EQ(s.pose.elbow_angle_rad, -kPi);
  EXPECT_NEAR(s.miss_distance, free_close.miss_distance, 1e-12);
  // With the negative bend requested, the fold is -pi and allowed.
  const Solution2 negative =
      SolveTwoBone(kLimb, close, WithLimits(negative_fold, Bend::kNegative));
  EXPECT_EQ(negative.outcome, Outcome::kTooClose);
}

// Limits, stretch and soften at the extremes of the accepted range: finite
// answers, within the limits, as close as the grid relative to the limb.
TEST(OptionsAtExtremeScalesTest, FiniteAndWithinLimits) {
  const JointLimits limits{0.5, 1.0, -0.3, 0.3};
  for (double scale : {1e-300, 1e-150, 1.0, 1e150, 1e300 / 4}) {
    const Limb2 limb{{scale, -scale}, scale, 0.5 * scale};
    for (Vec2 target : {Vec2{scale, -scale}, Vec2{-scale, 0.2 * scale},
                        Vec2{3.5 * scale, 0.1 * scale}}) {
      const Solution2 limited = SolveTwoBone(limb, target, WithLimits(limits));
      EXPECT_TRUE(SatisfiesLimits(limits, limited.pose)) << scale;
      EXPECT_TRUE(std::isfinite(limited.miss_distance)) << scale;
      EXPECT_TRUE(std::isfinite(limited.pose.end.x)) << scale;
      EXPECT_LE(
          limited.miss_distance,
          GridMinimum(limb, target, limits, kGridSteps) + 1e-9 * 1.5 * scale)
          << scale;
      SolveOptions stretch;
      stretch.stretch = {.enabled = true, .max_ratio = 2.0};
      const Solution2 stretched = SolveTwoBone(limb, target, stretch);
      EXPECT_TRUE(std::isfinite(stretched.pose.end.x)) << scale;
      EXPECT_TRUE(std::isfinite(stretched.pose.end.y)) << scale;
      EXPECT_GE(stretched.stretch_factor, 1.0);
      EXPECT_LE(stretched.stretch_factor, 2.0);
      SolveOptions soften;
      soften.soften = 0.5;
      const Solution2 softened = SolveTwoBone(limb, target, soften);
      EXPECT_TRUE(std::isfinite(softened.pose.end.x)) << scale;
      EXPECT_TRUE(std::isfinite(softened.soften_distance)) << scale;
      EXPECT_GE(softened.soften_distance, 0.0);
    }
  }
  // A target 1e10 limb lengths away from a tiny limb: the softened aim keeps
  // its direction.
  const Limb2 tiny{{0, 0}, 1e-300, 1e-300};
  SolveOptions soften;
  soften.soften = 0.25;
  const Solution2 s = SolveTwoBone(tiny, {3e-290, 4e-290}, soften);
  EXPECT_TRUE(IsReached(s.outcome));
  EXPECT_NEAR(std::atan2(s.pose.end.y, s.pose.end.x), std::atan2(4.0, 3.0),
              1e-12);
  EXPECT_NEAR(std::hypot(s.pose.end.x, s.pose.end.y) / 2e-300,
              SoftenedDistance(0.25, 5e-290, 2e-300) / 2e-300, 1e-12);
}

SolveOptions WithStretch(double max_ratio) {
  SolveOptions options;
  options.stretch = {.enabled = true, .max_ratio = max_ratio};
  return options;
}

TEST(StretchSolveTest, BelowAtAndAboveMaxRatio) {
  const Limb2 limb{{1.0, 1.0}, 1.0, 1.0};  // s = 2
  const double max_ratio = 1.5;
  struct Row {
    double distance;
    Outcome outcome;
    double factor;
    double miss;
  };
  for (const Row& row : {Row{2.5, Outcome::kReachedSingular, 1.25, 0.0},
                         Row{3.0, Outcome::kReachedSingular, 1.5, 0.0},
                         Row{4.0, Outcome::kTooFar, 1.5, 1.0},
                         Row{100.0, Outcome::kTooFar, 1.5, 97.0}}) {
    const double c = std::cos(0.7), sn = std::sin(0.7);
    const Vec2 target{1.0 + row.distance * c, 1.0 + row.distance * sn};
    const Solution2 s = SolveTwoBone(limb, target, WithStretch(max_ratio));
    EXPECT_EQ(s.outcome, row.outcome) << row.distance;
    EXPECT_NEAR(s.stretch_factor, row.factor, 1e-15) << row.distance;
    EXPECT_NEAR(s.miss_distance, row.miss, 1e-12) << row.distance;
    EXPECT_EQ(s.pose.elbow_angle_rad, 0.0);
    EXPECT_NEAR(s.pose.shoulder_angle_rad, 0.7, 1e-15);
    // Positions use the scaled bones.
    EXPECT_NEAR(Distance(s.pose.elbow, limb.root), s.stretch_factor, 1e-14);
    EXPECT_NEAR(Distance(s.pose.end, limb.root), 2.0 * s.stretch_factor, 1e-14);
    EXPECT_EQ(s.miss_distance, Distance(s.pose.end, target));
    EXPECT_FALSE(s.has_other_pose);
  }
}

TEST(StretchSolveTest, NotNeededOrOffIsBitIdentical) {
  const Limb2 limb{{1.0, 1.0}, 1.0, 1.0};
  for (double distance : {0.0, 0.5, 1.5, 2.0, 2.0 + 1e-10}) {
    const Vec2 target{1.0 + distance * 0.6, 1.0 + distance * 0.8};
    const Solution2 plain = SolveTwoBone(limb, target, {});
    ExpectBitIdentical(SolveTwoBone(limb, target, WithStretch(3.0)), plain);
    SolveOptions disabled;
    disabled.stretch = {.enabled = false, .max_ratio = 3.0};
    ExpectBitIdentical(SolveTwoBone(limb, target, disabled), plain);
  }
  // max_ratio 1 never stretches: the rigid too-far answer.
  const Vec2 far{5.0, 4.0};
  ExpectBitIdentical(SolveTwoBone(limb, far, WithStretch(1.0)),
                     SolveTwoBone(limb, far, {}));
}

SolveOptions WithSoften(double soften) {
  SolveOptions options;
  options.soften = soften;
  return options;
}

TEST(SoftenSolveTest, EndAtTheSoftenedDistanceAlongTheRay) {
  const Limb2 limb{{0.5, -1.0}, 1.2, 0.8};  // s = 2
  for (double soften : {0.05, 0.2, 1.0}) {
    for (double distance : {1.7, 1.95, 2.0, 2.5, 40.0}) {
      const double c = std::cos(-2.0), sn = std::sin(-2.0);
      const Vec2 target{0.5 + distance * c, -1.0 + distance * sn};
      const double softened = SoftenedDistance(soften, distance, 2.0);
      if (!(softened < distance)) continue;
      const Solution2 s = SolveTwoBone(limb, target, WithSoften(soften));
      // The softened target's outcome: reached (singular when the curve has
      // come within the tolerance of s).
      EXPECT_EQ(s.outcome,
                distance <= 2.5
                    ? Outcome::kReached
                    : SolveTwoBone(
                          limb, {0.5 + softened * c, -1.0 + softened * sn}, {})
                          .outcome)
          << soften << " " << distance;
      EXPECT_TRUE(IsReached(s.outcome));
      const Vec2 end{s.pose.end.x - 0.5, s.pose.end.y + 1.0};
      EXPECT_NEAR(std::hypot(end.x, end.y), softened, 1e-12);
      EXPECT_NEAR(std::atan2(end.y, end.x), -2.0, 1e-12);
      EXPECT_NEAR(s.soften_distance, distance - softened, 1e-15);
      EXPECT_GT(s.soften_distance, 0.0);
      EXPECT_EQ(s.miss_distance, Distance(s.pose.end, target));
      EXPECT_NEAR(s.miss_distance, s.soften_distance, 1e-12);
      EXPECT_FALSE(s.has_other_pose);
      EXPECT_EQ(s.stretch_factor, 1.0);
    }
  }
}

TEST(SoftenSolveTest, NearerThanTheSoftStartIsBitIdentical) {
  const Limb2 limb{{0.5, -1.0}, 1.2, 0.8};
  for (double distance : {0.0, 0.3, 0.4, 1.0, 1.6}) {
    const Vec2 target{0.5 + distance * 0.8, -1.0 - distance * 0.6};
    ExpectBitIdentical(SolveTwoBone(limb, target, WithSoften(0.2)),
                       SolveTwoBone(limb, target, {}));
  }
}

// With every option off, answers are bit-identical to the default options'.
TEST(OptionsOffTest, BitIdenticalOverRandomTargets) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coordinate(-6.0, 6.0);
  std::uniform_real_distribution<double> length(0.1, 3.0);
  SolveOptions off;
  off.limits.reset();
  off.stretch = {.enabled = false, .max_ratio = 2.0};
  off.soften = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const Limb2 limb{
        {coordinate(rng), coordinate(rng)}, length(rng), length(rng)};
    const Vec2 target{coordinate(rng), coordinate(rng)};
    const Solution2 a = SolveTwoBone(limb, target, {});
    const Solution2 b = SolveTwoBone(limb, target, off);
    ASSERT_EQ(std::memcmp(&a.outcome, &b.outcome, sizeof a.outcome), 0);
    ASSERT_EQ(std::memcmp(&a.pose, &b.pose, sizeof a.pose), 0);
    ASSERT_EQ(
        std::memcmp(&a.miss_distance, &b.miss_distance, sizeof a.miss_distance),
        0);
    ASSERT_EQ(a.has_other_pose, b.has_other_pose);
    ASSERT_EQ(std::memcmp(&a.other_pose, &b.other_pose, sizeof a.other_pose),
              0);
    ASSERT_EQ(b.stretch_factor, 1.0);
    ASSERT_EQ(b.soften_distance, 0.0);
  }
}

// With limits, stretch or soften the batch is SolveTwoBone per target.
TEST(BatchOptionsTest, ShapedBatchesEqualTheScalarSolver) {
  const Limb2 limb{{0.5, -0.25}, 2.0, 1.5};
  std::vector<double> xs, ys;
  for (int i = 0; i < 200; ++i) {
    xs.push_back(-6.0 + 0.06 * i);
    ys.push_back(3.0 - 0.031 * i);
  }
  xs.push_back(0.5);  // the root
  ys.push_back(-0.25);
  std::vector<SolveOptions> cases(4);
  cases[0].limits = JointLimits{-1.0, 2.0, -0.5, 1.5};
  cases[1].stretch = {.enabled = true, .max_ratio = 1.3};
  cases[2].soften = 0.3;
  cases[3].bend = Bend::kNegative;  // off: the kernel
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const std::size_t n = xs.size();
    std::vector<Outcome> outcome(n);
    std::vector<double> shoulder(n), elbow(n), miss(n), end_x(n), end_y(n),
        factor(n, -1.0), soften(n, -1.0);
    SolveTwoBoneBatch(
        limb, xs, ys, cases[c],
        {outcome, shoulder, elbow, miss, end_x, end_y, factor, soften});
    for (std::size_t i = 0; i < n; ++i) {
      const Solution2 s = SolveTwoBone(limb, {xs[i], ys[i]}, cases[c]);
      ASSERT_EQ(outcome[i], s.outcome) << c << " " << i;
      if (c == 3) {  // the vectorised kernel: equal to ~1e-15
        EXPECT_NEAR(shoulder[i], s.pose.shoulder_angle_rad, 1e-12);
        EXPECT_NEAR(end_x[i], s.pose.end.x, 1e-12);
      } else {
        EXPECT_TRUE(BitEqual(shoulder[i], s.pose.shoulder_angle_rad));
        EXPECT_TRUE(BitEqual(elbow[i], s.pose.elbow_angle_rad));
        EXPECT_TRUE(BitEqual(miss[i], s.miss_distance));
        EXPECT_TRUE(BitEqual(end_x[i], s.pose.end.x));
        EXPECT_TRUE(BitEqual(end_y[i], s.pose.end.y));
      }
      EXPECT_EQ(factor[i], s.stretch_factor);
      EXPECT_EQ(soften[i], s.soften_distance);
    }
  }
}

}  // namespace
}  // namespace ik
