// ozz-animation's IKTwoBoneJob test suite ported to SolveTwoBoneJoints, case
// by case: the same chains, targets, poles and expected corrections.
// Scenarios and expectations from ozz-animation
// (test/animation/runtime/ik_two_bone_job_tests.cc, MIT licence, (c) 2017
// Guillaume Blanc). ozz's pole is a direction: ikd's pole point is the root
// joint's origin plus it. ozz compares floats to 2e-3; ikd is exact to
// rounding, so these compare to kQuatTolerance.
#include <cmath>
#include <numbers>
#include <ostream>
#include <string>

#include "gtest/gtest.h"
#include "ik/two_bone_joints.h"
#include "solver/joints_test_util.h"

namespace ik {
namespace {

using joints_test::Affine;
using joints_test::ApplyCorrections;
using joints_test::AxisAngle;
using joints_test::AxisAngleMatrix;
using joints_test::Distance;
using joints_test::FromFrame;
using joints_test::Origin;
using joints_test::SameRotation;
using joints_test::Scaling;
using joints_test::ToFrame;
using joints_test::TransformPoint;
using joints_test::TransformVector;
using joints_test::Translation;

constexpr double kPi = std::numbers::pi;
constexpr double kQuatTolerance = 1e-12;
// A reached end is on the target to this, model units (ozz's chains are 2
// long and their parents scale them by at most 3).
constexpr double kReachTolerance = 1e-12;

const Quat kIdentity{0, 0, 0, 1};
constexpr Vec3 kX{1, 0, 0}, kY{0, 1, 0}, kZ{0, 0, 1};

// ozz's chain: start at the origin, mid at +y turned a quarter about z, end
// at (1, 1, 0); the mid axis is (start - mid) x (end - mid) = +z.
Frame3 BaseStart() { return {}; }
Frame3 BaseMid() {
  return ToFrame(Translation(kY) * AxisAngleMatrix(kZ, kPi / 2));
}
Frame3 BaseEnd() { return ToFrame(Translation({1, 1, 0})); }

JointsRequest BaseRequest() {
  JointsRequest r;
  r.root_joint = BaseStart();
  r.elbow_joint = BaseMid();
  r.end_joint = BaseEnd();
  r.elbow_axis = kZ;
  r.pole = kY;  // ozz's default pole_vector, from the root at the origin
  return r;
}

// Every answer also passes SolveChecked's checks, and a reached one with
// full weight and no soften has the end on the target.
JointsSolution Solve(const JointsRequest& r) {
  const JointsSolution s = joints_test::SolveChecked(r);
  if (IsReached(s.outcome) && r.weight == 1.0 && r.soften == 0.0) {
    EXPECT_LE(Distance(Origin(ApplyCorrections(r, s).end), r.target),
              kReachTolerance)
        << "outcome " << OutcomeName(s.outcome);
  }
  return s;
}

// Reached as ozz's EXPECT_REACHED means it: the corrected end on the target.
bool EndOnTarget(const JointsRequest& r, const JointsSolution& s) {
  return Distance(Origin(ApplyCorrections(r, s).end), r.target) <= 1e-9;
}

// ozz: JobValidity. ozz refuses a non-unit mid_axis; ikd normalises it
// (differs by design) and refuses only a zero or non-finite one.
TEST(OzzPort, Validity) {
  JointsRequest r = BaseRequest();
  r.target = {0, 1, 1};
  const JointsSolution unit = Solve(r);
  r.elbow_axis = {0, 0, 7.5};
  const JointsSolution scaled = Solve(r);
  EXPECT_TRUE(SameRotation(scaled.root_correction, unit.root_correction, 0));
  EXPECT_TRUE(SameRotation(scaled.elbow_correction, unit.elbow_correction, 0));
  r.elbow_axis = {0, 0, 0};
  const auto error = ValidateJointsRequest(r);
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->field, "elbow_axis");
}

struct Parent {
  std::string name;
  Affine matrix;
};

void PrintTo(const Parent& p, std::ostream* os) { *os << p.name; }

class OzzStartJointCorrection : public ::testing::TestWithParam<Parent> {};

// ozz: StartJointCorrection. Under every parent (identity, translated,
// rotated, uniformly and non-uniformly scaled, mirrored) the corrections are
// those of the bare chain: the solve is in the start joint's coordinates.
TEST_P(OzzStartJointCorrection, SameCorrectionsUnderEveryParent) {
  const Affine& parent = GetParam().matrix;
  JointsRequest r = BaseRequest();
  r.root_joint = ToFrame(parent * FromFrame(BaseStart()));
  r.elbow_joint = ToFrame(parent * FromFrame(BaseMid()));
  r.end_joint = ToFrame(parent * FromFrame(BaseEnd()));
  r.pole = TransformVector(parent, kY);  // + the start's origin below
  r.pole = {r.pole.x + r.root_joint.origin.x, r.pole.y + r.root_joint.origin.y,
            r.pole.z + r.root_joint.origin.z};
  struct Case {
    Vec3 target;
    Quat start;
  };
  const Case cases[] = {{{1, 1, 0}, kIdentity},  // no correction expected
                        {{0, 1, 1}, AxisAngle(kY, -kPi / 2)},   // 90
                        {{-1, 1, 0}, AxisAngle(kY, kPi)},       // 180 behind
                        {{0, 1, -1}, AxisAngle(kY, kPi / 2)}};  // 270
  for (const Case& c : cases) {
    r.target = TransformPoint(parent, c.target);
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, c.start, kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, kQuatTolerance));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Parents, OzzStartJointCorrection,
    ::testing::Values(Parent{"Identity", Affine{}},
                      Parent{"Translated", Translation(kY)},
                      // ozz's FromEuler(pi / 3, 0, 0): a yaw about y.
                      Parent{"Rotated", AxisAngleMatrix(kY, kPi / 3)},
                      Parent{"UniformlyScaled", Scaling({2, 2, 2})},
                      Parent{"NonUniformlyScaled", Scaling({1, 2, 1})},
                      Parent{"Mirrored", Scaling({-3, -3, -3})}),
    [](const ::testing::TestParamInfo<Parent>& param_info) {
      return param_info.param.name;
    });

// ozz: Pole. The chain plane turns to hold the pole.
TEST(OzzPort, Pole) {
  struct Case {
    Vec3 pole;
    Vec3 target;
    Quat start;
  };
  const Case cases[] = {{kY, {1, 1, 0}, kIdentity},
                        {kZ, {1, 0, 1}, AxisAngle(kX, kPi / 2)},
                        {{0, 0, -1}, {1, 0, -1}, AxisAngle(kX, -kPi / 2)},
                        {kX, {1, -1, 0}, AxisAngle(kZ, -kPi / 2)},
                        {{-1, 0, 0}, {-1, 1, 0}, AxisAngle(kZ, kPi / 2)}};
  for (const Case& c : cases) {
    JointsRequest r = BaseRequest();
    r.pole = c.pole;
    r.target = c.target;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, c.start, kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, kQuatTolerance));
  }
}

// ozz: ZeroScale. ozz answers identity corrections for zero-scale joints;
// ikd refuses a frame that is not invertible (differs by design).
TEST(OzzPort, ZeroScale) {
  JointsRequest r = BaseRequest();
  r.root_joint = r.elbow_joint = r.end_joint = ToFrame(Scaling({0, 0, 0}));
  const auto error = ValidateJointsRequest(r);
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->field, "root_joint");
}

// ozz: Soften. ikd's soften is 0 = off and 1 = strongest with an exponential
// curve; ozz's is 1 = off and 0 = strongest with a quartic one (differs by
// design): each ozz soften value s maps to ikd's 1 - s, and where ozz says
// "not reached" ikd's outcome is that of the softened target (reached) with
// a positive soften_distance, the end short of the target.
TEST(OzzPort, Soften) {
  JointsRequest r = BaseRequest();
  r.pole = kY;
  {  // reachable: ozz soften 1 (off) = ikd 0
    r.target = {2, 0, 0};
    r.soften = 0.0;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReachedSingular);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, AxisAngle(kZ, -kPi / 2),
                             kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, AxisAngle(kZ, kPi / 2),
                             kQuatTolerance));
  }
  for (double x : {2.0 * 0.5, 2.0 * 0.4}) {  // reachable, softened (0.5)
    r.target = {x, 0, 0};
    r.soften = 0.5;
    const JointsSolution s = Solve(r);
    EXPECT_TRUE(IsReached(s.outcome));
    EXPECT_EQ(s.soften_distance, 0.0);
    EXPECT_TRUE(EndOnTarget(r, s));
  }
  struct Unreached {
    double x, soften;
  };
  // ozz (1.2, 0.5), (1.2, 0 = ozz's strongest = ikd's 1), (2, 0.5).
  for (const Unreached& u :
       {Unreached{1.2, 0.5}, Unreached{1.2, 1.0}, Unreached{2.0, 0.5}}) {
    r.target = {u.x, 0, 0};
    r.soften = u.soften;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached) << u.x << " " << u.soften;
    EXPECT_GT(s.soften_distance, 0.0);
    EXPECT_FALSE(EndOnTarget(r, s));
    EXPECT_NEAR(s.miss_distance, s.soften_distance, 1e-12);
  }
  {  // not reachable, a bit too far, soften off
    r.target = {3, 0, 0};
    r.soften = 0.0;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kTooFar);
    EXPECT_FALSE(EndOnTarget(r, s));
    EXPECT_NEAR(s.miss_distance, 1.0, 1e-12);
  }
}

// ozz: Twist. The chain turns about the root -> target line.
TEST(OzzPort, Twist) {
  JointsRequest r = BaseRequest();
  r.target = {1, 1, 0};
  const Vec3 line{1, 1, 0};
  struct Case {
    double twist_rad;
    Quat start;
  };
  for (const Case& c :
       {Case{0, kIdentity}, Case{kPi / 2, AxisAngle(line, kPi / 2)},
        Case{kPi, AxisAngle(line, -kPi)}, Case{2 * kPi, kIdentity}}) {
    r.twist_angle_rad = c.twist_rad;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, c.start, kQuatTolerance))
        << c.twist_rad;
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, kQuatTolerance));
  }
}

// ozz: Weight. ozz clamps a weight outside [0, 1]; ikd refuses it (differs
// by design). ozz's `reached` is false below full weight; ikd's outcome is
// the full-weight one and miss_distance that of the weighted answer.
TEST(OzzPort, Weight) {
  JointsRequest r = BaseRequest();
  r.target = {2, 0, 0};
  {  // maximum weight
    r.weight = 1.0;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReachedSingular);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, AxisAngle(kZ, -kPi / 2),
                             kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, AxisAngle(kZ, kPi / 2),
                             kQuatTolerance));
  }
  for (double w : {1.1, -0.1}) {  // ozz clamps these
    r.weight = w;
    const auto error = ValidateJointsRequest(r);
    ASSERT_TRUE(error.has_value()) << w;
    EXPECT_EQ(error->field, "weight");
  }
  {  // zero weight
    r.weight = 0.0;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReachedSingular);
    EXPECT_FALSE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, kIdentity, 0));
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, 0));
  }
  {  // half weight
    r.weight = 0.5;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReachedSingular);
    EXPECT_FALSE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, AxisAngle(kZ, -kPi / 4),
                             kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, AxisAngle(kZ, kPi / 4),
                             kQuatTolerance));
  }
}

// ozz: PoleTargetAlignment. A pole on the root -> target line leaves ozz's
// start correction undefined; ikd keeps the input bend side and turns the
// root by the smallest rotation onto the target ray (differs by design: it
// is defined), here pi / 4 about z.
TEST(OzzPort, PoleTargetAlignment) {
  JointsRequest r = BaseRequest();
  r.pole = kY;
  {  // reachable, ozz's qstart undefined
    r.target = {0, std::numbers::sqrt2, 0};
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, AxisAngle(kZ, kPi / 4), 1e-12));
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, kQuatTolerance));
  }
  {  // reachable, defined qstart (a pole just off the line)
    r.target = {0.001, std::numbers::sqrt2, 0};
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(EndOnTarget(r, s));
    // ozz's own tolerance: the target is 0.001 off the exact pi / 4 and
    // identity answers.
    EXPECT_TRUE(SameRotation(s.root_correction, AxisAngle(kZ, kPi / 4), 2e-3));
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, 2e-3));
  }
  {  // full extent, ozz's qstart undefined, end not reached
    r.target = {0, 3, 0};
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kTooFar);
    EXPECT_FALSE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.elbow_correction, AxisAngle(kZ, kPi / 2),
                             kQuatTolerance));
    // ikd: already straight toward the target, the root does not turn.
    EXPECT_TRUE(SameRotation(s.root_correction, kIdentity, kQuatTolerance));
    EXPECT_NEAR(s.end.x, 0.0, 1e-15);
    EXPECT_NEAR(s.end.y, 2.0, 1e-15);
  }
}

// ozz: MidAxis. The axis's sign chooses the opening branch.
TEST(OzzPort, MidAxis) {
  JointsRequest r = BaseRequest();
  r.target = {1, 1, 0};
  {  // positive mid axis
    r.elbow_axis = kZ;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(SameRotation(s.root_correction, kIdentity, kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, kQuatTolerance));
  }
  {  // negative mid axis: the other branch, mirrored through the y axis
    r.elbow_axis = {0, 0, -1};
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(
        SameRotation(s.root_correction, AxisAngle(kY, kPi), kQuatTolerance));
    EXPECT_TRUE(
        SameRotation(s.elbow_correction, AxisAngle(kZ, kPi), kQuatTolerance));
  }
  {  // aligned joints: the end moved to (0, 2, 0)
    r.end_joint = ToFrame(Translation({0, 2, 0}));
    r.elbow_axis = kZ;
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReached);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, kIdentity, kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, AxisAngle(kZ, -kPi / 2),
                             kQuatTolerance));
  }
}

// ozz: AlignedJointsAndTarget. A straight chain along x, targets on its line.
TEST(OzzPort, AlignedJointsAndTarget) {
  JointsRequest r;
  r.root_joint = {};
  r.elbow_joint = ToFrame(Translation(kX));
  r.end_joint = ToFrame(Translation({2, 0, 0}));
  r.elbow_axis = kZ;
  r.pole = kY;
  {  // aligned and reachable
    r.target = {2, 0, 0};
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kReachedSingular);
    EXPECT_TRUE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, kIdentity, kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, kQuatTolerance));
  }
  {  // aligned and unreachable
    r.target = {3, 0, 0};
    const JointsSolution s = Solve(r);
    EXPECT_EQ(s.outcome, Outcome::kTooFar);
    EXPECT_FALSE(EndOnTarget(r, s));
    EXPECT_TRUE(SameRotation(s.root_correction, kIdentity, kQuatTolerance));
    EXPECT_TRUE(SameRotation(s.elbow_correction, kIdentity, kQuatTolerance));
  }
}

// ozz: ZeroLengthStartTarget. The target at the root: folded, the upper bone
// toward the pole (already there), the mid bent -90 degrees.
TEST(OzzPort, ZeroLengthStartTarget) {
  JointsRequest r = BaseRequest();
  r.target = r.root_joint.origin;
  const JointsSolution s = Solve(r);
  EXPECT_EQ(s.outcome, Outcome::kTargetAtRoot);
  EXPECT_TRUE(SameRotation(s.root_correction, kIdentity, kQuatTolerance));
  EXPECT_TRUE(SameRotation(s.elbow_correction, AxisAngle(kZ, -kPi / 2),
                           kQuatTolerance));
  EXPECT_NEAR(s.elbow_angle_rad, kPi, 1e-15);
}

// ozz: ZeroLengthBoneChain. ozz only checks that it does not crash and is
// not reached; ikd refuses zero-length bones (differs by design).
TEST(OzzPort, ZeroLengthBoneChain) {
  JointsRequest r;
  r.target = kX;
  r.pole = kY;
  const auto error = ValidateJointsRequest(r);
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->field, "elbow_joint");
}

}  // namespace
}  // namespace ik
