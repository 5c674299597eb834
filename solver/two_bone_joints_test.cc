#include "ik/two_bone_joints.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "solver/joints_test_util.h"

namespace ik {
namespace {

using joints_test::Affine;
using joints_test::ApplyCorrections;
using joints_test::AxisAngle;
using joints_test::AxisAngleMatrix;
using joints_test::Corrected;
using joints_test::Distance;
using joints_test::FromFrame;
using joints_test::Inverse;
using joints_test::Norm;
using joints_test::Origin;
using joints_test::SameRotation;
using joints_test::Scaling;
using joints_test::SolveChecked;
using joints_test::ToFrame;
using joints_test::TransformPoint;
using joints_test::TransformVector;
using joints_test::Translation;

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / kPi;
// A reached end is on the target to this, relative to the chain's size.
constexpr double kReachRelative = 1e-9;
constexpr double kQuatTolerance = 1e-12;
constexpr Vec3 kX{1, 0, 0}, kY{0, 1, 0}, kZ{0, 0, 1};
const Quat kIdentity{0, 0, 0, 1};

Vec3 Sub(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 Add(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 Mul(Vec3 a, double k) { return {a.x * k, a.y * k, a.z * k}; }
double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// A chain from its parent's model matrix and three local transforms: the
// root's, the elbow's (relative to the root) and the end's (relative to the
// elbow), composed as a skeleton does.
JointsRequest Chain(const Affine& parent, const Affine& root_local,
                    const Affine& elbow_local, const Affine& end_local) {
  JointsRequest r;
  const Affine root = parent * root_local;
  const Affine elbow = root * elbow_local;
  r.root_joint = ToFrame(root);
  r.elbow_joint = ToFrame(elbow);
  r.end_joint = ToFrame(elbow * end_local);
  return r;
}

// The corrected chain's size, model units: what "relative" is relative to.
double ChainSize(const Corrected& c) {
  return Distance(Origin(c.root), Origin(c.elbow)) +
         Distance(Origin(c.elbow), Origin(c.end));
}

// The elbow in the half-plane bounded by the root -> target line that holds
// the pole: coplanar with them, on the pole's side. Both tests are
// invariant under the affine maps of a root's parents (a mirror flips both
// cross products alike).
void ExpectElbowOnPoleSide(const JointsRequest& r, const JointsSolution& s) {
  const Vec3 root = r.root_joint.origin;
  const Vec3 t = Sub(r.target, root), e = Sub(s.elbow, root),
             p = Sub(r.pole, root);
  const Vec3 elbow_side = Cross(t, e), pole_side = Cross(t, p);
  EXPECT_LE(std::abs(Dot(elbow_side, Cross(t, pole_side))),
            1e-9 * Norm(elbow_side) * Norm(Cross(t, pole_side)))
      << "elbow off the root-target-pole plane";
  EXPECT_GT(Dot(elbow_side, pole_side), 0.0) << "elbow on the far side";
}

// The end on the ray root -> target, model space.
void ExpectOnTargetRay(const JointsRequest& r, const JointsSolution& s) {
  const Vec3 t = Sub(r.target, r.root_joint.origin);
  const Vec3 e = Sub(s.end, r.root_joint.origin);
  EXPECT_LE(Norm(Cross(t, e)), 1e-12 * Norm(t) * Norm(e));
  EXPECT_GT(Dot(t, e), 0.0);
}

void ExpectEndOnTarget(const JointsRequest& r, const JointsSolution& s) {
  const Corrected c = ApplyCorrections(r, s);
  EXPECT_LE(Distance(Origin(c.end), r.target), kReachRelative * ChainSize(c))
      << "outcome " << OutcomeName(s.outcome);
}

// --- Golden values -----------------------------------------------------------

// The classic tutorial triangle (sides 104, 185, 225): a straight arm along
// x, the target at (225, 0, 0), the pole above. The tutorial's degrees
// (54.4424 at the root, 98.3425 interior at the elbow) are its 4-decimal
// radians converted; the exact values from acos of the law of cosines are
// 54.441177266 and 98.343900715 deg. The root turns up by the root angle;
// the elbow turns by minus the bend (180 - 98.3439 deg) about +z, which
// closes it from straight.
TEST(TwoBoneJointsGolden, ClassicTriangle) {
  JointsRequest r = Chain(Affine{}, Affine{}, Translation({104, 0, 0}),
                          Translation({185, 0, 0}));
  r.target = {225, 0, 0};
  r.pole = {0, 100, 0};
  const JointsSolution s = SolveChecked(r);
  ASSERT_EQ(s.outcome, Outcome::kReached);
  ExpectEndOnTarget(r, s);
  const double root_rad =
      std::acos((104.0 * 104 + 225.0 * 225 - 185.0 * 185) / (2.0 * 104 * 225));
  const double interior_rad =
      std::acos((104.0 * 104 + 185.0 * 185 - 225.0 * 225) / (2.0 * 104 * 185));
  EXPECT_NEAR(root_rad * kDegPerRad, 54.4424, 2e-3);
  EXPECT_NEAR(interior_rad * kDegPerRad, 98.3425, 2e-3);
  EXPECT_NEAR(root_rad * kDegPerRad, 54.441177266, 1e-9);
  EXPECT_NEAR(interior_rad * kDegPerRad, 98.343900715, 1e-9);
  EXPECT_TRUE(SameRotation(s.root_correction, AxisAngle(kZ, root_rad), 1e-15));
  EXPECT_TRUE(SameRotation(s.elbow_correction,
                           AxisAngle(kZ, -(kPi - interior_rad)), 1e-15));
  EXPECT_NEAR(s.elbow_angle_rad, kPi - interior_rad, 1e-14);
  EXPECT_NEAR(s.elbow.x, 104 * std::cos(root_rad), 1e-12);
  EXPECT_NEAR(s.elbow.y, 104 * std::sin(root_rad), 1e-12);
  EXPECT_NEAR(s.elbow.z, 0.0, 1e-12);
  EXPECT_LE(s.miss_distance, 225 * 1e-15);
  EXPECT_EQ(s.soften_distance, 0.0);
}

// A 3-4-5 right angle: bones 3 and 4 straight along x, target at distance 5
// on y with the pole at +x: the bend is exactly 90 deg, and the root turns
// the upper bone to atan2(4, 3) off the target line toward the pole.
TEST(TwoBoneJointsGolden, RightTriangle) {
  JointsRequest r =
      Chain(Affine{}, Affine{}, Translation({3, 0, 0}), Translation({4, 0, 0}));
  r.target = {0, 5, 0};
  r.pole = {10, 2.5, 0};
  const JointsSolution s = SolveChecked(r);
  ASSERT_EQ(s.outcome, Outcome::kReached);
  ExpectEndOnTarget(r, s);
  ExpectElbowOnPoleSide(r, s);
  EXPECT_NEAR(s.elbow_angle_rad, kPi / 2, 1e-15);
  // The elbow: 3 from the root at atan(4 / 3) from the target line, i.e.
  // (3 * 4 / 5, 3 * 3 / 5) = (2.4, 1.8).
  EXPECT_NEAR(s.elbow.x, 2.4, 1e-14);
  EXPECT_NEAR(s.elbow.y, 1.8, 1e-14);
  EXPECT_NEAR(s.elbow.z, 0.0, 1e-14);
}

// --- Parents: the solve is in the root's coordinates ------------------------

struct ParentCase {
  std::string name;
  Affine parent;
};

void PrintTo(const ParentCase& c, std::ostream* os) { *os << c.name; }

// A shear: x gains 0.5 y and 0.25 z.
Affine Shear() {
  Affine a;
  a.m[0][1] = 0.5;
  a.m[0][2] = 0.25;
  return a;
}

class TwoBoneJointsParents : public ::testing::TestWithParam<ParentCase> {};

// A bent arm with a skewed hinge, under every kind of parent: the end
// reaches each reachable target to 1e-9 of the chain's size, the elbow on
// the pole side, and the corrections are those of the bare arm.
TEST_P(TwoBoneJointsParents, ReachesAndMatchesTheBareChain) {
  const Affine root_local =
      Translation({0.3, -0.2, 0.5}) * AxisAngleMatrix({1, 2, 3}, 0.7);
  const Affine elbow_local =
      Translation({1.2, 0.1, -0.2}) * AxisAngleMatrix({-2, 1, 0.5}, 1.1);
  const Affine end_local =
      Translation({0.9, 0.4, 0.3}) * AxisAngleMatrix({0, 1, 1}, -0.4);
  const Affine& parent = GetParam().parent;
  JointsRequest bare = Chain(Affine{}, root_local, elbow_local, end_local);
  JointsRequest posed = Chain(parent, root_local, elbow_local, end_local);
  bare.elbow_axis = posed.elbow_axis = {0.2, -0.3, 1.0};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int reached = 0;
  for (int i = 0; i < 200; ++i) {
    // A target and pole in the bare chain's model space; the posed chain's
    // are their images under the parent.
    bare.target = {2 * unit(rng), 2 * unit(rng), 2 * unit(rng)};
    bare.pole = {3 * unit(rng), 3 * unit(rng), 3 * unit(rng)};
    bare.twist_angle_rad = posed.twist_angle_rad = unit(rng);
    posed.target = TransformPoint(parent, bare.target);
    posed.pole = TransformPoint(parent, bare.pole);
    const JointsSolution a = SolveChecked(bare);
    const JointsSolution b = SolveChecked(posed);
    ASSERT_EQ(a.outcome, b.outcome) << i;
    EXPECT_TRUE(SameRotation(a.root_correction, b.root_correction, 1e-9)) << i;
    EXPECT_TRUE(SameRotation(a.elbow_correction, b.elbow_correction, 1e-9))
        << i;
    EXPECT_NEAR(a.elbow_angle_rad, b.elbow_angle_rad, 1e-9);
    const Vec3 elbow_image = TransformPoint(parent, a.elbow);
    EXPECT_LE(Distance(elbow_image, b.elbow), 1e-9 * (1 + Norm(b.elbow)));
    if (b.outcome == Outcome::kReached) {
      ++reached;
      ExpectEndOnTarget(posed, b);
      if (posed.twist_angle_rad == 0.0) ExpectElbowOnPoleSide(posed, b);
    }
  }
  EXPECT_GT(reached, 50);
}

INSTANTIATE_TEST_SUITE_P(
    Parents, TwoBoneJointsParents,
    ::testing::Values(ParentCase{"Identity", Affine{}},
                      ParentCase{"Moved", Translation({5, -3, 2}) *
                                              AxisAngleMatrix({1, -1, 2}, 2.5)},
                      ParentCase{"UniformlyScaled", Scaling({3, 3, 3})},
                      ParentCase{"NonUniformlyScaled",
                                 AxisAngleMatrix({0, 1, 0}, 0.3) *
                                     Scaling({1, 2.5, 0.5})},
                      ParentCase{"Mirrored", Scaling({-1, 1, 1})},
                      ParentCase{"MirroredAndScaled", Scaling({-2, -0.5, 3})},
                      ParentCase{"Sheared", Shear()}),
    [](const ::testing::TestParamInfo<ParentCase>& param_info) {
      return param_info.param.name;
    });

// With no twist the pole side holds under every parent, mirrored included.
TEST_P(TwoBoneJointsParents, ElbowOnThePoleSide) {
  const Affine& parent = GetParam().parent;
  JointsRequest r =
      Chain(parent, Affine{}, Translation({1, 0, 0}), Translation({1, 0, 0}));
  r.target = TransformPoint(parent, {1.2, 0.5, 0.3});
  for (const Vec3 pole : {Vec3{0, 5, 0}, Vec3{0, -5, 0}, Vec3{0, 0, 5},
                          Vec3{1, 1, -4}, Vec3{-3, 0.2, 0.1}}) {
    r.pole = TransformPoint(parent, pole);
    const JointsSolution s = SolveChecked(r);
    ASSERT_EQ(s.outcome, Outcome::kReached);
    ExpectEndOnTarget(r, s);
    ExpectElbowOnPoleSide(r, s);
  }
}

// --- Outcomes ----------------------------------------------------------------

// Bones 2 and 1 along x, perpendicular hinge z.
JointsRequest StraightArm() {
  JointsRequest r =
      Chain(Affine{}, Affine{}, Translation({2, 0, 0}), Translation({1, 0, 0}));
  r.pole = {0, 4, 0};
  return r;
}

TEST(TwoBoneJointsOutcome, TooFarIsStraightOnTheRay) {
  JointsRequest r = StraightArm();
  r.target = {2, 3, 4};  // distance sqrt(29) > 3
  const JointsSolution s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kTooFar);
  ExpectOnTargetRay(r, s);
  EXPECT_NEAR(s.elbow_angle_rad, 0.0, 1e-15);
  EXPECT_NEAR(s.miss_distance, std::sqrt(29.0) - 3, 1e-14);
  EXPECT_NEAR(Distance(s.end, {}), 3.0, 1e-14);
}

// A subnormal lower bone is a valid chain: its bend is a number (the lower
// bone's direction is scaled away from underflow, not divided by a norm that
// rounds to 0).
TEST(TwoBoneJointsOutcome, SubnormalLowerBoneHasAFiniteBend) {
  JointsRequest r = Chain(Affine{}, Affine{}, Translation({1, 0, 0}),
                          Translation({0, 1e-310, 0}));
  r.target = {1, 1, 1};
  r.pole = {0, 0, 1};
  ASSERT_FALSE(ValidateJointsRequest(r).has_value());
  const JointsSolution s = SolveTwoBoneJoints(r);
  EXPECT_EQ(s.outcome, Outcome::kTooFar);
  EXPECT_TRUE(std::isfinite(s.elbow_angle_rad));
  EXPECT_GE(s.elbow_angle_rad, 0.0);
  EXPECT_LE(s.elbow_angle_rad, kPi);
}

TEST(TwoBoneJointsOutcome, TooCloseIsFoldedOnTheRay) {
  JointsRequest r = StraightArm();
  r.target = {0.2, 0.3, -0.1};  // closer than 2 - 1
  const JointsSolution s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kTooClose);
  ExpectOnTargetRay(r, s);
  EXPECT_NEAR(s.elbow_angle_rad, kPi, 1e-15);
  EXPECT_NEAR(Distance(s.end, {}), 1.0, 1e-14);
  EXPECT_NEAR(s.miss_distance, 1.0 - std::sqrt(0.14), 1e-14);
}

TEST(TwoBoneJointsOutcome, SingularAtBothBoundaries) {
  JointsRequest r = StraightArm();
  r.target = {0, 3, 0};
  JointsSolution s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kReachedSingular);
  ExpectEndOnTarget(r, s);
  EXPECT_NEAR(s.elbow_angle_rad, 0.0, 1e-15);
  r.target = {0, 0, 1};
  s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kReachedSingular);
  ExpectEndOnTarget(r, s);
  EXPECT_NEAR(s.elbow_angle_rad, kPi, 1e-15);
}

// A straight limb turns the side it would bend to, unit(h x u), toward the
// pole: here the pole is below, so the elbow is.
TEST(TwoBoneJointsOutcome, StraightInputBendsTowardThePole) {
  JointsRequest r = StraightArm();
  r.target = {2.5, 0.2, 0};
  r.pole = {1, -3, 0.5};
  const JointsSolution s = SolveChecked(r);
  ASSERT_EQ(s.outcome, Outcome::kReached);
  ExpectEndOnTarget(r, s);
  ExpectElbowOnPoleSide(r, s);
}

// The answer is on the opening branch whatever the input pose: an arm bent
// the "wrong" way about its hinge comes out mirrored, on the right one.
TEST(TwoBoneJointsOutcome, OpeningBranchWhateverTheInput) {
  for (double input_rad : {-2.5, -1.0, -0.1, 0.0, 0.1, 1.0, 2.5, kPi}) {
    JointsRequest r =
        Chain(Affine{}, Affine{}, Translation({2, 0, 0}),
              AxisAngleMatrix(kZ, input_rad) * Translation({1.5, 0, 0}));
    r.target = {1.0, 2.0, 0.5};
    r.pole = {0, 0, 3};
    const JointsSolution s = SolveChecked(r);
    ASSERT_EQ(s.outcome, Outcome::kReached) << input_rad;
    ExpectEndOnTarget(r, s);
    ExpectElbowOnPoleSide(r, s);
    // Opening: a further positive turn about the hinge moves the end away
    // from the root, i.e. h . ((root - elbow) x (end - elbow)) > 0 with h in
    // model space (the corrected elbow frame's image of +z).
    const Corrected c = ApplyCorrections(r, s);
    const Vec3 h = TransformVector(c.elbow, kZ);
    const Vec3 to_root = Sub(Origin(c.root), Origin(c.elbow));
    const Vec3 to_end = Sub(Origin(c.end), Origin(c.elbow));
    EXPECT_GT(Dot(h, Cross(to_root, to_end)), 0.0) << input_rad;
  }
}

TEST(TwoBoneJointsOutcome, TargetAtRootFoldsTowardThePoleIgnoringTwist) {
  JointsRequest r = StraightArm();
  r.target = {};
  r.pole = {0, 0, -2};
  r.twist_angle_rad = 1.0;
  const JointsSolution s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kTargetAtRoot);
  EXPECT_NEAR(s.elbow_angle_rad, kPi, 1e-15);
  EXPECT_NEAR(s.elbow.x, 0.0, 1e-15);
  EXPECT_NEAR(s.elbow.y, 0.0, 1e-15);
  EXPECT_NEAR(s.elbow.z, -2.0, 1e-15);
  EXPECT_NEAR(Distance(s.end, {}), 1.0, 1e-15);
  r.twist_angle_rad = 0.0;
  const JointsSolution untwisted = SolveChecked(r);
  EXPECT_TRUE(SameRotation(s.root_correction, untwisted.root_correction, 0));
}

// A pole on the root -> target line keeps the input pose's bend side: the
// arm bent in the xy plane toward +y stays so.
TEST(TwoBoneJointsOutcome, DegeneratePoleKeepsTheBendSide) {
  for (const Vec3 pole : {Vec3{3, 0, 0}, Vec3{-1, 0, 0}, Vec3{}}) {
    JointsRequest r =
        Chain(Affine{}, Affine{},
              Translation({1, 0, 0}) * AxisAngleMatrix(kZ, -kPi / 2),
              Translation({1, 0, 0}));
    // Input: elbow at (1, 0, 0), end at (1, -1, 0): bent toward... the
    // elbow is on the +x+y side of the root -> end line.
    r.target = {1.5, 0, 0};
    r.pole = pole;
    const JointsSolution s = SolveChecked(r);
    ASSERT_EQ(s.outcome, Outcome::kReached);
    ExpectEndOnTarget(r, s);
    EXPECT_NEAR(s.elbow.z, 0.0, 1e-15);
    EXPECT_GT(s.elbow.y, 0.0);
  }
}

// A degenerate pole with the target behind the end: the bend plane keeps
// its normal (+z, the hinge's), reached or straight and exactly opposite
// (the half-turn case).
TEST(TwoBoneJointsOutcome, DegeneratePoleWithTheTargetBehind) {
  for (const Vec3 target : {Vec3{-2, 0, 0}, Vec3{-5, 0, 0}}) {
    for (const Vec3 pole : {Vec3{5, 0, 0}, Vec3{-7, 0, 0}, Vec3{}}) {
      JointsRequest r = StraightArm();
      r.target = target;
      r.pole = pole;
      const JointsSolution s = SolveChecked(r);
      ASSERT_TRUE(s.outcome == Outcome::kReached ||
                  s.outcome == Outcome::kTooFar);
      ExpectOnTargetRay(r, s);
      EXPECT_NEAR(s.elbow.z, 0.0, 1e-15);
      const Vec3 hinge = TransformVector(ApplyCorrections(r, s).elbow, kZ);
      EXPECT_NEAR(hinge.z, 1.0, 1e-15);
      if (s.outcome == Outcome::kReached) {
        ExpectEndOnTarget(r, s);
        EXPECT_GT(Cross(target, s.elbow).z, 0.0);
      }
    }
  }
}

TEST(TwoBoneJointsOutcome, TwistTurnsTheWholeChainAboutTheTargetLine) {
  JointsRequest r = StraightArm();
  r.target = {1.5, 1.0, 0.5};
  const JointsSolution plain = SolveChecked(r);
  for (double twist_rad : {0.3, -1.2, kPi}) {
    r.twist_angle_rad = twist_rad;
    const JointsSolution s = SolveChecked(r);
    ASSERT_EQ(s.outcome, Outcome::kReached);
    ExpectEndOnTarget(r, s);
    const Vec3 expected =
        TransformPoint(AxisAngleMatrix(r.target, twist_rad), plain.elbow);
    EXPECT_LE(Distance(s.elbow, expected), 1e-14) << twist_rad;
    EXPECT_TRUE(SameRotation(s.elbow_correction, plain.elbow_correction, 0));
  }
}

// --- Weight, soften, tolerance -----------------------------------------------

TEST(TwoBoneJointsWeight, ZeroIsIdentityFullIsTheSolve) {
  JointsRequest r = StraightArm();
  r.target = {1.0, 1.5, -0.5};
  r.weight = 0.0;
  const JointsSolution none = SolveChecked(r);
  EXPECT_EQ(none.outcome, Outcome::kReached);  // of the full-weight solve
  EXPECT_TRUE(SameRotation(none.root_correction, kIdentity, 0));
  EXPECT_TRUE(SameRotation(none.elbow_correction, kIdentity, 0));
  EXPECT_EQ(none.end.x, 3.0);
  EXPECT_NEAR(none.miss_distance, Distance({3, 0, 0}, r.target), 1e-15);
  EXPECT_EQ(none.elbow_angle_rad, 0.0);
  r.weight = 1.0;
  const JointsSolution full = SolveChecked(r);
  r.weight = 0.5;
  const JointsSolution half = SolveChecked(r);
  EXPECT_EQ(half.outcome, full.outcome);
  // nlerp at one half from the identity is the half-angle rotation: w and
  // the vector part of q / |q + 1|.
  const auto halfway = [](Quat q) {
    const double n = std::hypot(std::hypot(q.x, q.y), std::hypot(q.z, q.w + 1));
    return Quat{q.x / n, q.y / n, q.z / n, (q.w + 1) / n};
  };
  EXPECT_TRUE(
      SameRotation(half.root_correction, halfway(full.root_correction), 1e-15));
  EXPECT_TRUE(SameRotation(half.elbow_correction,
                           halfway(full.elbow_correction), 1e-15));
  EXPECT_NEAR(half.elbow_angle_rad, full.elbow_angle_rad / 2, 1e-14);
  EXPECT_GT(half.miss_distance, 0.1);
}

TEST(TwoBoneJointsSoften, AimsShortOnTheRayWithTheHingesReach) {
  JointsRequest r = StraightArm();
  r.target = {0, 2.9, 0};
  r.soften = 0.25;
  const JointsSolution s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kReached);
  ExpectOnTargetRay(r, s);
  // SoftenedDistance with d_max = 3: ds = 2.25, da = 0.75.
  const double aim = 2.25 + 0.75 * (1 - std::exp(-(2.9 - 2.25) / 0.75));
  EXPECT_NEAR(Distance(s.end, {}), aim, 1e-14);
  EXPECT_NEAR(s.soften_distance, 2.9 - aim, 1e-14);
  EXPECT_NEAR(s.miss_distance, 2.9 - aim, 1e-14);
}

TEST(TwoBoneJointsTolerance, WithinToleranceOfReachIsSingular) {
  JointsRequest r = StraightArm();
  r.target = {0, 3.001, 0};
  EXPECT_EQ(SolveChecked(r).outcome, Outcome::kTooFar);
  r.tolerance = 0.01;
  EXPECT_EQ(SolveChecked(r).outcome, Outcome::kReachedSingular);
}

// --- Skewed hinges -----------------------------------------------------------

// The end's distance from the root at every hinge turn, sampled through the
// skeleton: the independent d_min and d_max of a skewed hinge.
void SampledRange(const JointsRequest& r, double* d_min, double* d_max) {
  const Affine root = FromFrame(r.root_joint);
  const Affine elbow = FromFrame(r.elbow_joint);
  const Affine end_local = Inverse(elbow) * FromFrame(r.end_joint);
  *d_min = INFINITY;
  *d_max = 0;
  constexpr int kSteps = 200000;
  for (int i = 0; i < kSteps; ++i) {
    const Affine turned =
        elbow * AxisAngleMatrix(r.elbow_axis, 2 * kPi * i / kSteps) * end_local;
    const double d = Distance(Origin(turned), Origin(root));
    *d_min = std::min(*d_min, d);
    *d_max = std::max(*d_max, d);
  }
}

TEST(TwoBoneJointsSkewedHinge, ReachesExactlyAndKnowsItsRange) {
  JointsRequest r = Chain(Affine{}, Affine{}, Translation({2, 0, 0}),
                          AxisAngleMatrix(kZ, 0.8) * Translation({1.5, 0, 0}));
  r.elbow_axis = {2.0, 0.3, 1.0};  // far from perpendicular to either bone
  r.pole = {0, 0, 5};
  double d_min, d_max;
  SampledRange(r, &d_min, &d_max);
  // Much narrower than [|upper - lower|, upper + lower] = [0.5, 3.5].
  EXPECT_GT(d_min, 0.5 + 2.0);
  EXPECT_LT(d_max, 3.5 - 0.03);
  for (double f : {0.01, 0.3, 0.5, 0.9, 0.99}) {
    const double d = d_min + f * (d_max - d_min);
    r.target = Mul(Vec3{1, 2, -1}, d / std::sqrt(6.0));
    const JointsSolution s = SolveChecked(r);
    ASSERT_EQ(s.outcome, Outcome::kReached) << f;
    ExpectEndOnTarget(r, s);
    ExpectElbowOnPoleSide(r, s);
  }
  // Beyond the hinge's own reach (but within upper + lower): too far, the
  // miss the sampled range's (to the sampling's resolution).
  r.target = {0, 0, d_max + 0.2};
  JointsSolution s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kTooFar);
  ExpectOnTargetRay(r, s);
  EXPECT_NEAR(s.miss_distance, 0.2, 1e-6);
  r.target = {0, 0, d_min - 0.05};
  s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kTooClose);
  ExpectOnTargetRay(r, s);
  EXPECT_NEAR(s.miss_distance, 0.05, 1e-6);
}

// Limits a skewed hinge cannot meet at all (it cannot straighten to within
// 0.05 rad): the reachable bend nearest them, its straightest, as LIMITED.
TEST(TwoBoneJointsSkewedHinge, LimitsItCannotMeet) {
  JointsRequest r = Chain(Affine{}, Affine{}, Translation({2, 0, 0}),
                          AxisAngleMatrix(kZ, 0.8) * Translation({1.5, 0, 0}));
  r.elbow_axis = {2.0, 0.3, 1.0};
  r.pole = {0, 0, 5};
  double d_min, d_max;
  SampledRange(r, &d_min, &d_max);
  r.elbow_limits = HingeLimits{0.0, 0.05};
  r.target = {0, 3, 0};
  const JointsSolution s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kLimited);
  ExpectOnTargetRay(r, s);
  EXPECT_NEAR(Distance(s.end, {}), d_max, 1e-6);
  EXPECT_GT(s.elbow_angle_rad, 0.05);
}

// --- Limits ------------------------------------------------------------------

// The distance root -> end at interior bend b, law of cosines (bones 2, 1).
double DistanceAtBend(double bend_rad) {
  return std::sqrt(4 + 1 + 2 * 2 * 1 * std::cos(bend_rad));
}

TEST(TwoBoneJointsLimits, BindTheBendBothWays) {
  JointsRequest r = StraightArm();
  r.elbow_limits = HingeLimits{0.5, 2.0};
  {  // needs a bend above 2.0: folded to the limit, on the ray
    r.target = Mul(Vec3{1, 1, 0}, DistanceAtBend(2.6) / std::sqrt(2.0));
    const JointsSolution s = SolveChecked(r);
    EXPECT_EQ(s.outcome, Outcome::kLimited);
    EXPECT_NEAR(s.elbow_angle_rad, 2.0, 1e-12);
    ExpectOnTargetRay(r, s);
    EXPECT_NEAR(Distance(s.end, {}), DistanceAtBend(2.0), 1e-13);
    EXPECT_NEAR(s.miss_distance, DistanceAtBend(2.0) - DistanceAtBend(2.6),
                1e-13);
  }
  {  // needs a bend below 0.5
    r.target = Mul(Vec3{0, 1, 1}, DistanceAtBend(0.2) / std::sqrt(2.0));
    const JointsSolution s = SolveChecked(r);
    EXPECT_EQ(s.outcome, Outcome::kLimited);
    EXPECT_NEAR(s.elbow_angle_rad, 0.5, 1e-12);
    ExpectOnTargetRay(r, s);
  }
  {  // too far: straight is excluded, so limited too
    r.target = {0, 5, 0};
    const JointsSolution s = SolveChecked(r);
    EXPECT_EQ(s.outcome, Outcome::kLimited);
    EXPECT_NEAR(s.elbow_angle_rad, 0.5, 1e-12);
  }
  {  // target at the root: folding is excluded
    r.target = {};
    const JointsSolution s = SolveChecked(r);
    EXPECT_EQ(s.outcome, Outcome::kLimited);
    EXPECT_NEAR(s.elbow_angle_rad, 2.0, 1e-12);
  }
  {  // inside: the limits change nothing
    r.target = Mul(Vec3{1, 0, 1}, DistanceAtBend(1.2) / std::sqrt(2.0));
    const JointsSolution s = SolveChecked(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_NEAR(s.elbow_angle_rad, 1.2, 1e-12);
    ExpectEndOnTarget(r, s);
  }
  {  // exactly at a limit: reached
    r.target = Mul(Vec3{1, 0, 1}, DistanceAtBend(2.0) / std::sqrt(2.0));
    const JointsSolution s = SolveChecked(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    ExpectEndOnTarget(r, s);
  }
}

// The full-weight answer is limited; the weighted one is on the way to it.
TEST(TwoBoneJointsLimits, BindTheFullWeightAnswer) {
  JointsRequest r = StraightArm();
  r.elbow_limits = HingeLimits{0.0, 1.0};
  r.target = {0.5, 0.5, 0};
  r.weight = 0.5;
  const JointsSolution s = SolveChecked(r);
  EXPECT_EQ(s.outcome, Outcome::kLimited);
  EXPECT_NEAR(s.elbow_angle_rad, 0.5, 1e-12);
}

// --- End rotation ------------------------------------------------------------

// The rotation factor of a frame's linear part: its axes divided by their
// length, negated under a mirror.
Affine RotationOf(const Affine& a) {
  Affine r = a;
  const double det =
      a.m[0][0] * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) -
      a.m[0][1] * (a.m[1][0] * a.m[2][2] - a.m[1][2] * a.m[2][0]) +
      a.m[0][2] * (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]);
  const double k = std::cbrt(det);  // signed: a mirror's factor is negative
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][j] / k;
    r.m[i][3] = 0;
  }
  return r;
}

void ExpectSameLinear(const Affine& a, const Affine& b, double tolerance) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.m[i][j], b.m[i][j], tolerance) << i << "," << j;
    }
  }
}

TEST(TwoBoneJointsEndRotation, TheEndTakesTheRotation) {
  for (const Affine& parent :
       {Affine{}, Scaling({2, 2, 2}), Scaling({-1.5, -1.5, -1.5}),
        AxisAngleMatrix({1, 1, 0}, 0.4) * Scaling({1, -1, 1})}) {
    JointsRequest r = Chain(parent, AxisAngleMatrix(kX, 0.3),
                            Translation({2, 0, 0}) * AxisAngleMatrix(kY, 0.2),
                            Translation({1, 0, 0}));
    r.target = TransformPoint(parent, {1.0, 1.2, 0.4});
    r.pole = TransformPoint(parent, {0, 0, 3});
    const Quat goal = AxisAngle({1, -2, 0.5}, 2.0);
    r.end_rotation = Quat{goal.x * 3, goal.y * 3, goal.z * 3, goal.w * 3};
    const JointsSolution s = SolveChecked(r);
    ASSERT_EQ(s.outcome, Outcome::kReached);
    ExpectEndOnTarget(r, s);
    const Corrected c = ApplyCorrections(r, s);
    ExpectSameLinear(RotationOf(c.end), joints_test::Rotation(goal), 1e-12);

    // Half of the end rotation's weight: half-way on the shortest arc from
    // the rotation the end has with no end correction.
    r.end_rotation_weight = 0.5;
    const JointsSolution h = SolveChecked(r);
    const Corrected ch = ApplyCorrections(r, h);
    JointsSolution without = h;
    without.end_correction = kIdentity;
    const Affine before = RotationOf(ApplyCorrections(r, without).end);
    const Affine after = RotationOf(ch.end);
    const Affine target_rotation = joints_test::Rotation(goal);
    // The angles before -> after and after -> goal are equal.
    const auto angle = [](const Affine& a, const Affine& b) {
      double trace = 0;
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) trace += a.m[k][i] * b.m[k][i];
      }
      return std::acos(std::clamp((trace - 1) / 2, -1.0, 1.0));
    };
    EXPECT_NEAR(angle(before, after), angle(after, target_rotation), 1e-7);
    r.end_rotation_weight = 1.0;
  }
}

TEST(TwoBoneJointsEndRotation, WeightZeroKeepsTheEnd) {
  JointsRequest r = StraightArm();
  r.target = {1, 1, 1};
  r.end_rotation = AxisAngle(kY, 1.0);
  r.end_rotation_weight = 0.0;
  const JointsSolution s = SolveChecked(r);
  EXPECT_TRUE(SameRotation(s.end_correction, kIdentity, 0));
}

// --- Bad input ---------------------------------------------------------------

struct BadCase {
  std::string name;
  std::function<void(JointsRequest&)> mutate;
  std::string field;
  std::string message_part;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

JointsRequest GoodRequest() {
  JointsRequest r = StraightArm();
  r.target = {1, 1, 0};
  return r;
}

class TwoBoneJointsBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(TwoBoneJointsBadInput, IsRefusedNamingTheFieldAndValue) {
  JointsRequest r = GoodRequest();
  ASSERT_FALSE(ValidateJointsRequest(r).has_value());
  GetParam().mutate(r);
  const auto error = ValidateJointsRequest(r);
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->field, GetParam().field);
  EXPECT_NE(error->message.find(GetParam().field), std::string::npos)
      << error->message;
  EXPECT_NE(error->message.find(GetParam().message_part), std::string::npos)
      << error->message;
}

const double kNaN = std::nan("");

INSTANTIATE_TEST_SUITE_P(
    Rules, TwoBoneJointsBadInput,
    ::testing::Values(
        BadCase{"RootNotFinite",
                [](JointsRequest& r) { r.root_joint.x_axis.y = kNaN; },
                "root_joint", "nan"},
        BadCase{"RootHuge",
                [](JointsRequest& r) { r.root_joint.origin.z = 1e301; },
                "root_joint", "1e+301"},
        BadCase{"RootSingular",
                [](JointsRequest& r) {
                  r.root_joint.z_axis = {1, 1, 0};
                },
                "root_joint", "invertible"},
        BadCase{"RootZeroScale",
                [](JointsRequest& r) {
                  r.root_joint = ToFrame(Scaling({0, 0, 0}));
                },
                "root_joint", "invertible"},
        BadCase{"ElbowNotFinite",
                [](JointsRequest& r) { r.elbow_joint.origin.x = INFINITY; },
                "elbow_joint", "inf"},
        BadCase{"ElbowSingular",
                [](JointsRequest& r) {
                  r.elbow_joint.y_axis = r.elbow_joint.x_axis;
                },
                "elbow_joint", "invertible"},
        BadCase{"EndNotFinite",
                [](JointsRequest& r) { r.end_joint.z_axis.z = kNaN; },
                "end_joint", "nan"},
        BadCase{"ChainOutOfRangeInRootCoordinates",
                [](JointsRequest& r) {
                  r.root_joint = ToFrame(Scaling({1e-200, 1e-200, 1e-200}));
                  r.elbow_joint.origin = {1e150, 0, 0};
                  r.end_joint.origin = {2e150, 0, 0};
                },
                "elbow_joint", "root_joint's coordinates"},
        BadCase{"TargetOutOfRangeInRootCoordinates",
                [](JointsRequest& r) {
                  r.root_joint = ToFrame(Scaling({1e-200, 1e-200, 1e-200}));
                  r.elbow_joint = ToFrame(Translation({2e-200, 0, 0}) *
                                          Scaling({1e-200, 1e-200, 1e-200}));
                  r.end_joint = ToFrame(Translation({3e-200, 0, 0}) *
                                        Scaling({1e-200, 1e-200, 1e-200}));
                  r.target = {1e150, 0, 0};
                },
                "target", "root_joint's coordinates"},
        BadCase{"EndSingular",
                [](JointsRequest& r) { r.end_joint.y_axis = {}; }, "end_joint",
                "invertible"},
        BadCase{"TargetNotFinite", [](JointsRequest& r) { r.target.y = kNaN; },
                "target", "nan"},
        BadCase{"PoleNotFinite", [](JointsRequest& r) { r.pole.x = -INFINITY; },
                "pole", "-inf"},
        BadCase{"AxisZero", [](JointsRequest& r) { r.elbow_axis = {}; },
                "elbow_axis", "(0, 0, 0)"},
        BadCase{"AxisNotFinite",
                [](JointsRequest& r) { r.elbow_axis.z = kNaN; }, "elbow_axis",
                "nan"},
        BadCase{"ZeroUpperBone",
                [](JointsRequest& r) { r.elbow_joint.origin = {}; },
                "elbow_joint", "zero-length"},
        BadCase{
            "ZeroLowerBone",
            [](JointsRequest& r) { r.end_joint.origin = r.elbow_joint.origin; },
            "end_joint", "zero-length"},
        BadCase{"ElbowScaledNonUniformly",
                [](JointsRequest& r) {
                  r.elbow_joint.y_axis = {0, 1.00001, 0};
                },
                "elbow_joint", "uniform scale"},
        BadCase{"ElbowMirroredAgainstRoot",
                [](JointsRequest& r) {
                  r.elbow_joint.z_axis = {0, 0, -1};
                },
                "elbow_joint", "uniform scale"},
        BadCase{"ElbowSheared",
                [](JointsRequest& r) {
                  r.elbow_joint.y_axis = {0.01, 1, 0};
                },
                "elbow_joint", "uniform scale"},
        BadCase{"AxisAlongUpperBone",
                [](JointsRequest& r) {
                  r.elbow_axis = {1, 0, 0};
                },
                "elbow_axis", "parallel"},
        BadCase{"AxisAlongLowerBone",
                [](JointsRequest& r) {
                  r.end_joint.origin = {2, 1, 0};  // lower bone along +y
                  r.elbow_axis = {0, -3, 0};
                },
                "elbow_axis", "parallel"},
        BadCase{"TwistNotFinite",
                [](JointsRequest& r) { r.twist_angle_rad = INFINITY; },
                "twist_angle", "inf"},
        BadCase{"WeightAboveOne", [](JointsRequest& r) { r.weight = 1.5; },
                "weight", "1.5"},
        BadCase{"WeightNegative", [](JointsRequest& r) { r.weight = -0.1; },
                "weight", "-0.1"},
        BadCase{"WeightNaN", [](JointsRequest& r) { r.weight = kNaN; },
                "weight", "nan"},
        BadCase{"SoftenAboveOne", [](JointsRequest& r) { r.soften = 2; },
                "soften", "2"},
        BadCase{"ToleranceNegative", [](JointsRequest& r) { r.tolerance = -1; },
                "tolerance", "-1"},
        BadCase{"LimitsOutOfOrder",
                [](JointsRequest& r) {
                  r.elbow_limits = HingeLimits{1, 0.5};
                },
                "elbow_limits.min_angle", "1 > 0.5"},
        BadCase{"LimitsAbovePi",
                [](JointsRequest& r) {
                  r.elbow_limits = HingeLimits{0, 3.2};
                },
                "elbow_limits.max_angle", "3.2"},
        BadCase{"LimitsNegative",
                [](JointsRequest& r) {
                  r.elbow_limits = HingeLimits{-0.1, 1};
                },
                "elbow_limits.min_angle", "-0.1"},
        BadCase{"LimitsWithSoften",
                [](JointsRequest& r) {
                  r.elbow_limits = HingeLimits{0, 1};
                  r.soften = 0.2;
                },
                "elbow_limits", "soften 0.2"},
        BadCase{"EndRotationZero",
                [](JointsRequest& r) {
                  r.end_rotation = Quat{0, 0, 0, 0};
                },
                "end_rotation", "(0, 0, 0, 0)"},
        BadCase{"EndRotationNotFinite",
                [](JointsRequest& r) {
                  r.end_rotation = Quat{kNaN, 0, 0, 1};
                },
                "end_rotation", "nan"},
        BadCase{"EndRotationOnAScaledEnd",
                [](JointsRequest& r) {
                  r.end_rotation = Quat{};
                  r.end_joint.x_axis = {2, 0, 0};
                },
                "end_rotation", "uniform scale"},
        BadCase{"EndRotationWeightAboveOne",
                [](JointsRequest& r) { r.end_rotation_weight = 1.01; },
                "end_rotation_weight", "1.01"}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) {
      return param_info.param.name;
    });

// The rigidity test's tolerance is 1e-6 relative: a scale off by 1e-7 is
// still a rigid elbow, and the solve stays exact through its real matrix.
TEST(TwoBoneJointsValidation, RigidityToleranceIsRelative) {
  JointsRequest r = GoodRequest();
  r.elbow_joint.y_axis = {0, 1 + 1e-7, 0};
  EXPECT_FALSE(ValidateJointsRequest(r).has_value());
  r.elbow_joint.y_axis = {0, 1 + 1e-5, 0};
  EXPECT_TRUE(ValidateJointsRequest(r).has_value());
  // A uniformly scaled, rotated elbow is fine.
  JointsRequest scaled = Chain(Affine{}, Affine{},
                               Translation({2, 0, 0}) * Scaling({3, 3, 3}) *
                                   AxisAngleMatrix({1, 2, 3}, 1),
                               Translation({0.1, 0.3, -0.2}));
  scaled.target = {1, 1, 0};
  EXPECT_FALSE(ValidateJointsRequest(scaled).has_value());
  // A mirrored end with end_rotation is allowed (its rotation factor turns).
  scaled.end_joint =
      ToFrame(FromFrame(scaled.end_joint) * Scaling({-1, -1, -1}));
  scaled.end_rotation = Quat{};
  EXPECT_FALSE(ValidateJointsRequest(scaled).has_value());
}

// Chains near the ends of the double range solve as at unit size.
TEST(TwoBoneJointsValidation, ExtremeScalesGiveTheUnitAnswer) {
  JointsRequest unit = StraightArm();
  unit.target = {1.0, 1.5, -0.5};
  const JointsSolution expected = SolveChecked(unit);
  for (double k : {1e250, 1e-250}) {
    const Affine parent = Scaling({k, k, k});
    JointsRequest r =
        Chain(parent, Affine{}, Translation({2, 0, 0}), Translation({1, 0, 0}));
    r.target = TransformPoint(parent, unit.target);
    r.pole = TransformPoint(parent, unit.pole);
    const JointsSolution s = SolveChecked(r);
    EXPECT_EQ(s.outcome, expected.outcome) << k;
    EXPECT_TRUE(
        SameRotation(s.root_correction, expected.root_correction, 1e-14));
    EXPECT_TRUE(
        SameRotation(s.elbow_correction, expected.elbow_correction, 1e-14));
    EXPECT_LE(s.miss_distance, 1e-14 * k);
  }
}

// --- Random chains: never NaN, reached means on the target -------------------

TEST(TwoBoneJointsRandom, FiniteAndExactOnManyChains) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto vec = [&](double k) {
    return Vec3{k * unit(rng), k * unit(rng), k * unit(rng)};
  };
  int reached = 0;
  for (int i = 0; i < 2000; ++i) {
    Affine parent =
        Translation(vec(10)) * AxisAngleMatrix(vec(1), 3 * unit(rng));
    if (i % 3 == 1) parent = parent * Scaling({1 + unit(rng), -1.5, 0.7});
    if (i % 3 == 2) parent = parent * Shear();
    const Affine root_local = AxisAngleMatrix(vec(1), 3 * unit(rng));
    const Affine elbow_local = Translation(vec(2)) *
                               AxisAngleMatrix(vec(1), 3 * unit(rng)) *
                               Scaling({1.5, 1.5, 1.5});
    const Affine end_local =
        Translation(vec(1)) * AxisAngleMatrix(vec(1), 3 * unit(rng));
    JointsRequest r = Chain(parent, root_local, elbow_local, end_local);
    r.elbow_axis = vec(1);
    r.target = TransformPoint(parent, vec(4));
    r.pole = TransformPoint(parent, vec(4));
    r.twist_angle_rad = i % 2 ? unit(rng) : 0.0;
    r.weight = i % 5 ? 1.0 : std::abs(unit(rng));
    if (i % 7 == 0) r.elbow_limits = HingeLimits{0.2, 2.5};
    if (i % 11 == 0) r.soften = 0.3;
    if (i % 7 == 0) r.soften = 0.0;
    if (i % 4 == 0 && i % 3 == 0) r.end_rotation = AxisAngle(vec(1), 2.0);
    if (ValidateJointsRequest(r)) continue;  // e.g. an axis along a bone
    const JointsSolution s = SolveChecked(r);
    if (s.outcome == Outcome::kReached && r.weight == 1.0 && r.soften == 0) {
      ++reached;
      ExpectEndOnTarget(r, s);
    }
  }
  EXPECT_GT(reached, 300);
}

}  // namespace
}  // namespace ik

namespace ik {
namespace {

// An elbow frame rigid only to the test's tolerance (a scale off by 5e-7,
// a slight shear) is still solved exactly through its real matrix.
TEST(TwoBoneJointsValidation, NearlyRigidElbowStillReachesExactly) {
  JointsRequest r = Chain(Affine{}, Affine{}, Translation({2, 0, 0}),
                          AxisAngleMatrix(kZ, 0.5) * Translation({1.5, 0, 0}));
  r.elbow_joint.y_axis = {2e-7, 1 + 5e-7, 0};
  r.end_joint.origin =
      Add(r.elbow_joint.origin,
          TransformVector(FromFrame(r.elbow_joint),
                          {1.5 * std::cos(0.5), 1.5 * std::sin(0.5), 0}));
  r.pole = {0, 0, 4};
  for (const Vec3 target :
       {Vec3{1, 2, 1}, Vec3{0.5, -0.5, 0.3}, Vec3{-2, 1, 2}}) {
    r.target = target;
    const JointsSolution s = SolveChecked(r);
    ASSERT_EQ(s.outcome, Outcome::kReached);
    ExpectEndOnTarget(r, s);
  }
}

}  // namespace
}  // namespace ik
