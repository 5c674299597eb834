#include "ik/two_bone_solver.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "gtest/gtest.h"
#include "ik/forward_kinematics.h"
#include "solver/solver_test_util.h"

namespace ik {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / kPi;
// Accuracy the contract promises for a reached pose, relative to the limb's
// total length (roots within kMaxRootSpan total lengths of the origin).
constexpr double kReachAccuracy = 1e-9;
constexpr double kAngleTolerance = 1e-12;

void ExpectAllFinite(const Solution2& s) {
  for (double v :
       {s.pose.shoulder_angle_rad, s.pose.elbow_angle_rad, s.pose.elbow.x,
        s.pose.elbow.y, s.pose.end.x, s.pose.end.y, s.miss_distance}) {
    ASSERT_TRUE(std::isfinite(v)) << v;
  }
}

void ExpectAnglesInRange(const Pose2& pose) {
  EXPECT_GT(pose.shoulder_angle_rad, -kPi);
  EXPECT_LE(pose.shoulder_angle_rad, kPi);
  EXPECT_GE(pose.elbow_angle_rad, -kPi);
  EXPECT_LE(pose.elbow_angle_rad, kPi);
}

// The pose's positions agree with the forward kinematics of its angles to
// rounding (reached poses place elbow and end in closed form, not by forward
// kinematics): a few ulps of the limb's size.
void ExpectConsistent(const Limb2& limb, const Pose2& pose) {
  const Pose2 fk =
      ForwardKinematics(limb, pose.shoulder_angle_rad, pose.elbow_angle_rad);
  const double size = std::abs(limb.root.x) + std::abs(limb.root.y) +
                      limb.upper_length + limb.lower_length;
  const double allowance = 8 * std::numeric_limits<double>::epsilon() * size;
  EXPECT_NEAR(fk.elbow.x, pose.elbow.x, allowance);
  EXPECT_NEAR(fk.elbow.y, pose.elbow.y, allowance);
  EXPECT_NEAR(fk.end.x, pose.end.x, allowance);
  EXPECT_NEAR(fk.end.y, pose.end.y, allowance);
}

// Golden values of the classic tutorial triangle (sides 104, 185, 225): 0.9502
// rad between the upper bone and the target line and 1.7164 rad interior at
// the elbow. The tutorial's degrees (54.4424, 98.3425) are those rounded
// radians converted; the exact values, from acos of the law of cosines (an
// independent formula: the solver uses atan2 of a factored form), are
// 54.441177266 and 98.343900715 deg.
TEST(TwoBoneSolverTest, ClassicTriangle) {
  const Limb2 limb{{0, 0}, 104, 185};
  const Solution2 s = SolveTwoBone(limb, {225, 0}, {});
  ASSERT_EQ(s.outcome, Outcome::kReached);
  const double root_rad = -s.pose.shoulder_angle_rad;
  const double interior_rad = kPi - s.pose.elbow_angle_rad;
  constexpr double kTutorialRounding = 5e-5;  // rad: 4 decimals
  EXPECT_NEAR(root_rad, 0.9502, kTutorialRounding);
  EXPECT_NEAR(interior_rad, 1.7164, kTutorialRounding);
  constexpr double kTutorialDegreesRounding = 2e-3;  // deg
  EXPECT_NEAR(root_rad * kDegPerRad, 54.4424, kTutorialDegreesRounding);
  EXPECT_NEAR(interior_rad * kDegPerRad, 98.3425, kTutorialDegreesRounding);
  EXPECT_NEAR(
      root_rad,
      std::acos((104.0 * 104 + 225.0 * 225 - 185.0 * 185) / (2.0 * 104 * 225)),
      kAngleTolerance);
  EXPECT_NEAR(
      interior_rad,
      std::acos((104.0 * 104 + 185.0 * 185 - 225.0 * 225) / (2.0 * 104 * 185)),
      kAngleTolerance);
  EXPECT_LT(s.miss_distance, 1e-12);
  ASSERT_TRUE(s.has_other_pose);
  EXPECT_NEAR(s.other_pose.shoulder_angle_rad, root_rad, kAngleTolerance);
  EXPECT_NEAR(s.other_pose.elbow_angle_rad, -s.pose.elbow_angle_rad,
              kAngleTolerance);
}

TEST(TwoBoneSolverTest, ClassicTriangleRotatedKeepsAngleToTargetLine) {
  const Limb2 limb{{10, -20}, 104, 185};
  const double line_rad = std::atan2(160.0, 150.0);
  const Vec2 target{10 + 225 * std::cos(line_rad),
                    -20 + 225 * std::sin(line_rad)};
  const Solution2 s = SolveTwoBone(limb, target, {.bend = Bend::kNegative});
  ASSERT_EQ(s.outcome, Outcome::kReached);
  EXPECT_NEAR(s.pose.shoulder_angle_rad - line_rad, 0.9502, 5e-5);
  EXPECT_LT(s.pose.elbow_angle_rad, 0.0);
  EXPECT_LT(s.miss_distance, 1e-12);
}

// One row of the outcome table, with the expected pose.
struct EdgeCase {
  std::string name;
  Limb2 limb;
  Vec2 target;
  Bend bend;
  Outcome outcome;
  double shoulder_rad;
  double elbow_rad;
  double miss_distance;
};

class TwoBoneEdgeCaseTest : public testing::TestWithParam<EdgeCase> {};

TEST_P(TwoBoneEdgeCaseTest, OutcomePoseAndMiss) {
  const EdgeCase& c = GetParam();
  const Solution2 s = SolveTwoBone(c.limb, c.target, {.bend = c.bend});
  ExpectAllFinite(s);
  EXPECT_EQ(OutcomeName(s.outcome), OutcomeName(c.outcome));
  EXPECT_NEAR(s.pose.shoulder_angle_rad, c.shoulder_rad, kAngleTolerance);
  EXPECT_NEAR(s.pose.elbow_angle_rad, c.elbow_rad, kAngleTolerance);
  EXPECT_NEAR(s.miss_distance, c.miss_distance, 1e-12);
  EXPECT_NEAR(s.miss_distance, Distance(s.pose.end, c.target), 0.0);
  EXPECT_EQ(s.has_other_pose, c.outcome == Outcome::kReached);
  ExpectAnglesInRange(s.pose);
  ExpectConsistent(c.limb, s.pose);
}

const Limb2 kLongUpper{{0, 0}, 3, 1};  // s = 4, f = 2
const Limb2 kLongLower{{0, 0}, 1, 3};  // s = 4, f = 2
const Limb2 kEqual{{0, 0}, 2, 2};      // s = 4, f = 0

INSTANTIATE_TEST_SUITE_P(
    OutcomeTable, TwoBoneEdgeCaseTest,
    testing::Values(EdgeCase{"AtRootPositive",
                             kLongUpper,
                             {0, 0},
                             Bend::kPositive,
                             Outcome::kTargetAtRoot,
                             0.0,
                             kPi,
                             2.0},
                    EdgeCase{"AtRootNegative",
                             kLongUpper,
                             {0, 0},
                             Bend::kNegative,
                             Outcome::kTargetAtRoot,
                             0.0,
                             -kPi,
                             2.0},
                    EdgeCase{"AtRootEqualBones",
                             kEqual,
                             {0, 0},
                             Bend::kPositive,
                             Outcome::kTargetAtRoot,
                             0.0,
                             kPi,
                             0.0},
                    EdgeCase{"TooFarPositive",
                             kLongUpper,
                             {0, 6},
                             Bend::kPositive,
                             Outcome::kTooFar,
                             kPi / 2,
                             0.0,
                             2.0},
                    EdgeCase{"TooFarNegative",
                             kLongUpper,
                             {-6, 0},
                             Bend::kNegative,
                             Outcome::kTooFar,
                             kPi,
                             0.0,
                             2.0},
                    EdgeCase{"TooCloseLongUpper",
                             kLongUpper,
                             {1, 0},
                             Bend::kPositive,
                             Outcome::kTooClose,
                             0.0,
                             kPi,
                             1.0},
                    EdgeCase{"TooCloseLongUpperNegative",
                             kLongUpper,
                             {0, 1},
                             Bend::kNegative,
                             Outcome::kTooClose,
                             kPi / 2,
                             -kPi,
                             1.0},
                    EdgeCase{"TooCloseLongLower",
                             kLongLower,
                             {1, 0},
                             Bend::kPositive,
                             Outcome::kTooClose,
                             kPi,
                             kPi,
                             1.0},
                    EdgeCase{"TooCloseLongLowerNegative",
                             kLongLower,
                             {0, -1},
                             Bend::kNegative,
                             Outcome::kTooClose,
                             kPi / 2,
                             -kPi,
                             1.0},
                    EdgeCase{"ExactlyStretched",
                             kLongUpper,
                             {0, 4},
                             Bend::kPositive,
                             Outcome::kReachedSingular,
                             kPi / 2,
                             0.0,
                             0.0},
                    EdgeCase{"ExactlyStretchedNegative",
                             kLongUpper,
                             {0, -4},
                             Bend::kNegative,
                             Outcome::kReachedSingular,
                             -kPi / 2,
                             0.0,
                             0.0},
                    EdgeCase{"ExactlyFolded",
                             kLongUpper,
                             {2, 0},
                             Bend::kPositive,
                             Outcome::kReachedSingular,
                             0.0,
                             kPi,
                             0.0},
                    EdgeCase{"ExactlyFoldedNegative",
                             kLongLower,
                             {2, 0},
                             Bend::kNegative,
                             Outcome::kReachedSingular,
                             kPi,
                             -kPi,
                             0.0},
                    EdgeCase{"RightAngleElbowPositive",
                             {{0, 0}, 1, 1},
                             {1, 1},
                             Bend::kPositive,
                             Outcome::kReached,
                             0.0,
                             kPi / 2,
                             0.0},
                    EdgeCase{"RightAngleElbowNegative",
                             {{0, 0}, 1, 1},
                             {1, 1},
                             Bend::kNegative,
                             Outcome::kReached,
                             kPi / 2,
                             -kPi / 2,
                             0.0},
                    EdgeCase{"StretchedAlongMinusXIsPi",
                             kLongUpper,
                             {-4, 0},
                             Bend::kPositive,
                             Outcome::kReachedSingular,
                             kPi,
                             0.0,
                             0.0},
                    EdgeCase{"NegativeZeroTarget",
                             kLongUpper,
                             {-0.0, -0.0},
                             Bend::kPositive,
                             Outcome::kTargetAtRoot,
                             0.0,
                             kPi,
                             2.0}),
    [](const testing::TestParamInfo<EdgeCase>& param_info) {
      return param_info.param.name;
    });

TEST(TwoBoneSolverTest, TargetAtRootFollowsReferenceDirection) {
  const Limb2 limb{{5, 5}, 3, 1};
  const Solution2 s =
      SolveTwoBone(limb, {5, 5}, {.reference_direction = {0, -2}});
  ASSERT_EQ(s.outcome, Outcome::kTargetAtRoot);
  EXPECT_NEAR(s.pose.shoulder_angle_rad, -kPi / 2, kAngleTolerance);
  EXPECT_NEAR(s.pose.end.x, 5.0, 1e-12);
  EXPECT_NEAR(s.pose.end.y, 3.0, 1e-12);
}

TEST(TwoBoneSolverTest, ZeroReferenceDirectionMeansPlusX) {
  const Solution2 s =
      SolveTwoBone({{0, 0}, 3, 1}, {0, 0}, {.reference_direction = {0, 0}});
  EXPECT_EQ(s.pose.shoulder_angle_rad, 0.0);
}

TEST(TwoBoneSolverTest, ToleranceBoundariesAreInclusive) {
  const Limb2 limb{{0, 0}, 3, 1};
  const double tol = 0x1p-10;  // exact in binary, so the sums below are too
  const SolveOptions options{.tolerance = tol};
  EXPECT_EQ(SolveTwoBone(limb, {4 + tol, 0}, options).outcome,
            Outcome::kReachedSingular);
  EXPECT_EQ(SolveTwoBone(limb, {4 + 2 * tol, 0}, options).outcome,
            Outcome::kTooFar);
  EXPECT_EQ(SolveTwoBone(limb, {2 - tol, 0}, options).outcome,
            Outcome::kReachedSingular);
  EXPECT_EQ(SolveTwoBone(limb, {2 - 2 * tol, 0}, options).outcome,
            Outcome::kTooClose);
  EXPECT_EQ(SolveTwoBone(limb, {tol, 0}, options).outcome,
            Outcome::kTargetAtRoot);
  EXPECT_EQ(SolveTwoBone(limb, {4 - 2 * tol, 0}, options).outcome,
            Outcome::kReached);
}

// Found by the verifier's catalogue: d = s + tol with the default tolerance
// used to fall between "too far" (d > rounded s + tol) and "singular"
// (|d - s| <= tol) and produce NaN. Every boundary, one ulp either side, at
// several angles and scales, must classify and stay finite.
TEST(TwoBoneSolverTest, ToleranceBoundariesOneUlpEitherSideStayFinite) {
  for (double scale : {1e-6, 1.0, 104.0, 1e6}) {
    const Limb2 limb{{3 * scale, -2 * scale}, 104 * scale, 185 * scale};
    const double s = limb.upper_length + limb.lower_length;
    const double f = limb.lower_length - limb.upper_length;
    const double tol = EffectiveTolerance(limb, 0.0);
    for (double boundary : {s + tol, s - tol, f + tol, f - tol, s, f, tol}) {
      for (double d : {std::nextafter(boundary, 0.0), boundary,
                       std::nextafter(boundary, 1e300)}) {
        for (double a : {0.0, 0.3, 2.0, -1.0, 3.14159}) {
          const Vec2 target{limb.root.x + d * std::cos(a),
                            limb.root.y + d * std::sin(a)};
          for (Bend bend : {Bend::kPositive, Bend::kNegative}) {
            const Solution2 sol = SolveTwoBone(limb, target, {.bend = bend});
            ExpectAllFinite(sol);
            if (IsReached(sol.outcome)) {
              EXPECT_LE(sol.miss_distance, tol + 1e-12 * s) << d;
            }
          }
        }
      }
    }
  }
}

// Found by the fuzzer: scaled squares underflowed (a target 1e-200 from the
// root of a unit limb with tolerance 1e-300 came back straight, missing by
// 2) or overflowed (a target 1e10 from a 1e-300 limb with tolerance 1e9 was
// "at the root"). The outcome table is now evaluated unscaled and the reached
// formula in ratio form.
TEST(TwoBoneSolverTest, ExtremeRatiosOfDistanceToToleranceAndLength) {
  Solution2 s =
      SolveTwoBone({{0, 0}, 1, 1}, {1e-200, 0}, {.tolerance = 1e-300});
  EXPECT_EQ(s.outcome, Outcome::kReached);
  EXPECT_LE(s.miss_distance, 1e-15);
  EXPECT_NEAR(s.pose.elbow_angle_rad, kPi, 1e-12);
  s = SolveTwoBone({{0, 0}, 1e-300, 1e-300}, {1e10, 0}, {.tolerance = 1e9});
  EXPECT_EQ(s.outcome, Outcome::kTooFar);
  EXPECT_NEAR(s.miss_distance, 1e10, 1e-6);
  s = SolveTwoBone({{0, 0}, 1e-300, 1e-300}, {1e8, 0}, {.tolerance = 1e9});
  EXPECT_EQ(s.outcome, Outcome::kTargetAtRoot);
}

TEST(TwoBoneSolverTest, DefaultToleranceIsRelativeToTotalLength) {
  const Limb2 limb{{0, 0}, 3e6, 1e6};
  EXPECT_EQ(EffectiveTolerance(limb, 0.0), 4e6 * kDefaultRelativeTolerance);
  EXPECT_EQ(EffectiveTolerance(limb, 0.5), 0.5);
  const double s = 4e6;
  EXPECT_EQ(SolveTwoBone(limb, {s + 0.5 * s * 1e-9, 0}, {}).outcome,
            Outcome::kReachedSingular);
  EXPECT_EQ(SolveTwoBone(limb, {s + 2 * s * 1e-9, 0}, {}).outcome,
            Outcome::kTooFar);
}

// A target sliding through the too-close zone keeps its bend sign: the
// tutorial's limb flips there.
TEST(TwoBoneSolverTest, FoldedPosesKeepTheRequestedBend) {
  const Limb2 limb{{0, 0}, 3, 1};
  for (Bend bend : {Bend::kPositive, Bend::kNegative}) {
    const double expected = bend == Bend::kPositive ? kPi : -kPi;
    for (double x = -1.9; x <= 1.9; x += 0.1) {
      const Solution2 s = SolveTwoBone(limb, {x, 0.25}, {.bend = bend});
      ASSERT_EQ(s.outcome, Outcome::kTooClose) << x;
      EXPECT_EQ(s.pose.elbow_angle_rad, expected) << x;
    }
  }
}

TEST(TwoBoneSolverTest, TooFarIsClosestPoseStretchedTowardTarget) {
  const Limb2 limb{{1, 1}, 2, 1.5};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> distance(3.6, 1000);
  for (int i = 0; i < 1000; ++i) {
    const double a = angle(rng), d = distance(rng);
    const Vec2 target{1 + d * std::cos(a), 1 + d * std::sin(a)};
    const Solution2 s = SolveTwoBone(limb, target, {});
    ASSERT_EQ(s.outcome, Outcome::kTooFar);
    EXPECT_NEAR(s.miss_distance, d - 3.5, 1e-12 * d);
    EXPECT_EQ(s.pose.elbow_angle_rad, 0.0);
    // The end lies on the root->target segment.
    EXPECT_NEAR(Distance(limb.root, s.pose.end) + s.miss_distance, d,
                1e-12 * d);
  }
}

TEST(TwoBoneSolverTest, TooCloseIsClosestPoseOnTheRay) {
  for (const Limb2& limb : {kLongUpper, kLongLower}) {
    for (double a = -3.0; a <= 3.0; a += 0.37) {
      const double d = 1.2;
      const Vec2 target{d * std::cos(a), d * std::sin(a)};
      const Solution2 s = SolveTwoBone(limb, target, {});
      ASSERT_EQ(s.outcome, Outcome::kTooClose);
      EXPECT_NEAR(s.miss_distance, 2.0 - d, 1e-12);
      // End on the ray root->target at distance f = 2.
      EXPECT_NEAR(s.pose.end.x, 2.0 * std::cos(a), 1e-12);
      EXPECT_NEAR(s.pose.end.y, 2.0 * std::sin(a), 1e-12);
    }
  }
}

// No pose can do better than the closest one: sample poses densely and check
// none gets nearer to the target than the reported miss.
TEST(TwoBoneSolverTest, ClosestPoseBeatsEverySampledPose) {
  const Limb2 limb{{0, 0}, 2, 0.7};
  for (const Vec2 target : {Vec2{4, 1}, Vec2{0.3, -0.4}, Vec2{0, 0}}) {
    const Solution2 s = SolveTwoBone(limb, target, {});
    ASSERT_FALSE(IsReached(s.outcome));
    for (double a = -kPi; a < kPi; a += 0.01) {
      for (double b = -kPi; b < kPi; b += 0.01) {
        const Pose2 p = ForwardKinematics(limb, a, b);
        ASSERT_GE(Distance(p.end, target), s.miss_distance - 1e-12);
      }
    }
  }
}

// Root distance from the origin, in total limb lengths, of the random test.
constexpr double kMaxRootSpan = 1e3;

TEST(TwoBoneSolverTest, RandomReachableTargetsAtAllScalesLandWithinTolerance) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> log_scale(-6.0, 6.0);
  std::uniform_real_distribution<double> ratio(0.05, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int i = 0; i < 100000; ++i) {
    const double scale = std::pow(10.0, log_scale(rng));
    const double upper = scale, lower = scale * ratio(rng);
    const double s = upper + lower, f = upper - lower;
    const double root_span = kMaxRootSpan * s * (unit(rng) - 0.5);
    const bool swap = unit(rng) < 0.5;
    const Limb2 limb{{root_span, -root_span * unit(rng)},
                     swap ? lower : upper,
                     swap ? upper : lower};
    const double tol = EffectiveTolerance(limb, 0.0);
    const double d = f + 2 * tol + (s - f - 4 * tol) * unit(rng);
    const double a = angle(rng);
    const Vec2 target{limb.root.x + d * std::cos(a),
                      limb.root.y + d * std::sin(a)};
    const Bend bend = i % 2 ? Bend::kPositive : Bend::kNegative;
    const Solution2 sol = SolveTwoBone(limb, target, {.bend = bend});
    ASSERT_TRUE(IsReached(sol.outcome)) << i;
    ASSERT_LE(sol.miss_distance, kReachAccuracy * s) << i;
    if (sol.outcome == Outcome::kReached) {
      ASSERT_LE(Distance(sol.other_pose.end, target), kReachAccuracy * s) << i;
      ASSERT_EQ(sol.pose.elbow_angle_rad > 0, bend == Bend::kPositive) << i;
    }
    ExpectAnglesInRange(sol.pose);
  }
}

TEST(TwoBoneSolverTest, NearSingularTargetsStayAccurate) {
  const Limb2 limb{{0, 0}, 1.0, 1.0};
  for (double gap : {3e-9, 1e-8, 1e-7, 1e-5}) {
    for (double d : {2.0 - gap, gap}) {
      const Solution2 s = SolveTwoBone(limb, {d, 0}, {});
      ASSERT_EQ(s.outcome, Outcome::kReached) << d;
      EXPECT_LE(s.miss_distance, 1e-15) << d;
    }
  }
}

TEST(TwoBoneSolverTest, InvariantUnderMovingTheRoot) {
  const Vec2 offset{123.25, -77.5};
  for (const Vec2 target :
       {Vec2{2.5, 1}, Vec2{9, 9}, Vec2{0.5, 0}, Vec2{0, 0}}) {
    const Solution2 a = SolveTwoBone({{0, 0}, 3, 1}, target, {});
    const Solution2 b = SolveTwoBone(
        {offset, 3, 1}, {target.x + offset.x, target.y + offset.y}, {});
    EXPECT_EQ(a.outcome, b.outcome);
    EXPECT_NEAR(a.pose.shoulder_angle_rad, b.pose.shoulder_angle_rad, 1e-13);
    EXPECT_NEAR(a.pose.elbow_angle_rad, b.pose.elbow_angle_rad, 1e-13);
    EXPECT_NEAR(a.miss_distance, b.miss_distance, 1e-12);
  }
}

TEST(TwoBoneSolverTest, ExtremeFiniteInputsNeverGiveNaN) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> exponent(-300, 300);
  std::uniform_int_distribution<int> coin(0, 1);
  const auto random_value = [&] {
    const double v = std::pow(10.0, exponent(rng));
    return coin(rng) ? v : -v;
  };
  const auto random_length = [&] { return std::pow(10.0, exponent(rng)); };
  for (int i = 0; i < 100000; ++i) {
    const Limb2 limb{
        {random_value(), random_value()}, random_length(), random_length()};
    const SolveOptions options{
        .bend = coin(rng) ? Bend::kPositive : Bend::kNegative,
        .tolerance = coin(rng) ? 0.0 : random_length(),
        .reference_direction = {random_value(), random_value()}};
    const Solution2 s =
        SolveTwoBone(limb, {random_value(), random_value()}, options);
    ExpectAllFinite(s);
    ExpectAnglesInRange(s.pose);
  }
}

TEST(TwoBoneSolverTest, LargestAcceptedMagnitudesStayFinite) {
  const double m = kMaxMagnitude;
  const Limb2 limb{{-m, m}, m, m};
  for (const Vec2 target : {Vec2{m, -m}, Vec2{-m, m}, Vec2{0, 0}}) {
    for (double tol : {0.0, m}) {
      ExpectAllFinite(SolveTwoBone(limb, target, {.tolerance = tol}));
    }
  }
  const Limb2 tiny{{m, -m}, 1e-300, 1e-300};
  ExpectAllFinite(SolveTwoBone(tiny, {-m, m}, {}));
  ExpectAllFinite(SolveTwoBone(tiny, {-m, m}, {.tolerance = m}));
  const double denormal = std::numeric_limits<double>::denorm_min();
  ExpectAllFinite(
      SolveTwoBone({{denormal, 0}, 1, 1}, {denormal, denormal}, {}));
  // Subnormal bones: the power-of-two scaling must not overflow.
  for (const Vec2 target : {Vec2{0, 0}, Vec2{denormal, 0}, Vec2{1, 1}}) {
    const Solution2 s =
        SolveTwoBone({{0, 0}, denormal, 2 * denormal}, target, {});
    ExpectAllFinite(s);
  }
  EXPECT_EQ(SolveTwoBone({{0, 0}, denormal, denormal}, {0, 0}, {}).outcome,
            Outcome::kTargetAtRoot);
  EXPECT_EQ(SolveTwoBone({{0, 0}, denormal, denormal}, {1, 1}, {}).outcome,
            Outcome::kTooFar);
}

// The batch runs the vectorised kernel (batch_kernel_test.cc checks every
// instruction set); here, the public entry point against single solves.
TEST(TwoBoneSolverTest, BatchAgreesWithSingleSolves) {
  const Limb2 limb{{1, -2}, 104, 185};
  std::vector<double> xs, ys;
  for (double x = -400; x <= 400; x += 37) {
    for (double y = -400; y <= 400; y += 41) {
      xs.push_back(x);
      ys.push_back(y);
    }
  }
  const std::size_t n = xs.size();
  std::vector<Outcome> outcome(n);
  std::vector<double> shoulder(n), elbow(n), miss(n), end_x(n), end_y(n);
  const SolveOptions options{.bend = Bend::kNegative};
  SolveTwoBoneBatch(limb, xs, ys, options,
                    {outcome, shoulder, elbow, miss, end_x, end_y});
  for (std::size_t i = 0; i < n; ++i) {
    const Solution2 s = SolveTwoBone(limb, {xs[i], ys[i]}, options);
    constexpr double kAgreement = 1e-12 * 400;  // relative to the limb span
    ASSERT_EQ(outcome[i], s.outcome);
    ASSERT_NEAR(shoulder[i], s.pose.shoulder_angle_rad, 1e-12);
    ASSERT_NEAR(elbow[i], s.pose.elbow_angle_rad, 1e-12);
    ASSERT_NEAR(miss[i], s.miss_distance, kAgreement);
    ASSERT_NEAR(end_x[i], s.pose.end.x, kAgreement);
    ASSERT_NEAR(end_y[i], s.pose.end.y, kAgreement);
  }
}

}  // namespace
}  // namespace ik

namespace ik {
namespace {

// Found by the fuzzer: a subnormal target beside a unit-scale limb with equal
// bones (f = 0) is REACHED, and its scaled distance underflowed to 0, so the
// law of cosines divided by zero (NaN). The answer must be finite, reached,
// and on the target to rounding.
TEST(TwoBoneSolverTest, SubnormalTargetBesideEqualBonesIsFiniteAndReached) {
  const Limb2 limb{.root = {0, 0}, .upper_length = 104, .lower_length = 104};
  for (double y : {4.44659081257122e-323, 4.9406564584124654e-324 * 3}) {
    SolveOptions options;
    options.tolerance = 4.9406564584124654e-324;
    for (Bend bend : {Bend::kPositive, Bend::kNegative}) {
      options.bend = bend;
      const Solution2 s = SolveTwoBone(limb, {0, y}, options);
      EXPECT_EQ(s.outcome, Outcome::kReached) << y;
      EXPECT_TRUE(std::isfinite(s.pose.shoulder_angle_rad) &&
                  std::isfinite(s.pose.elbow_angle_rad))
          << y;
      EXPECT_LE(s.miss_distance, 1e-12) << y;
    }
  }
}

}  // namespace
}  // namespace ik
