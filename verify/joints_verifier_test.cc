// Joint-frame answers (VerifyJoints): right answers built here from
// hand-made poses pass, on plain, mirrored, non-uniformly scaled and skewed
// chains, with weight, limits, twist and end rotation; each planted fault
// fails naming its check. Links the verifier only, never the solver.
#include "verify/joints_verifier.h"

#include <cmath>
#include <string>
#include <vector>

#include "Eigen/Dense"
#include "Eigen/Geometry"
#include "gtest/gtest.h"
#include "verify/geometry.h"
#include "verify/logging.h"

namespace ik::verify {
namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

Vector3d E(const Vec3& v) { return {v.x, v.y, v.z}; }
Vec3 V(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Quat Q(const Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }
Quaterniond E(const Quat& q) { return {q.w, q.x, q.y, q.z}; }

// w >= 0 and at w = 0 the first non-zero of x, y, z positive.
Quat Canonical(Quaterniond q) {
  q.normalize();
  const double first = q.x() != 0 ? q.x() : q.y() != 0 ? q.y() : q.z();
  if (q.w() < 0 || (q.w() == 0 && first < 0)) q.coeffs() = -q.coeffs();
  return Q(q);
}

Quat AxisAngle(Vector3d axis, double angle_rad) {
  return Canonical(Quaterniond(AngleAxisd(angle_rad, axis.normalized())));
}

struct Affine {
  Matrix3d linear = Matrix3d::Identity();
  Vector3d origin = Vector3d::Zero();
};
Affine operator*(const Affine& a, const Affine& b) {
  return {a.linear * b.linear, a.origin + a.linear * b.origin};
}
Affine Inverse(const Affine& a) {
  return {a.linear.inverse(), -(a.linear.inverse() * a.origin)};
}
Affine FromFrame(const Frame3& f) {
  Affine a;
  a.linear << E(f.x_axis), E(f.y_axis), E(f.z_axis);
  a.origin = E(f.origin);
  return a;
}
Frame3 ToFrame(const Affine& a) {
  return {V(a.linear.col(0)), V(a.linear.col(1)), V(a.linear.col(2)),
          V(a.origin)};
}
Affine Linear(const Matrix3d& m) { return {m, Vector3d::Zero()}; }
Affine Translation(Vector3d t) { return {Matrix3d::Identity(), t}; }
Affine Turn(const Quat& q) {
  return Linear(E(q).normalized().toRotationMatrix());
}

// A chain under `parent`: the root at the parent's origin, the elbow one
// unit along the root's x, the end `lower` further along the elbow's x
// (straight, axis +z by default).
JointsCase Chain(const Affine& parent, double lower = 1.0) {
  JointsCase c;
  const Affine root = parent;
  const Affine elbow = root * Translation({1, 0, 0});
  c.root_joint = ToFrame(root);
  c.elbow_joint = ToFrame(elbow);
  c.end_joint = ToFrame(elbow * Translation({lower, 0, 0}));
  return c;
}

Vec3 ModelPoint(const JointsCase& c, Vector3d root_point) {
  const Affine root = FromFrame(c.root_joint);
  return V(root.linear * root_point + root.origin);
}

// The answer of applying weighted full corrections as a skeleton does
// (nlerp from the identity by c.weight), with the end rotation's turn.
JointsClaim Apply(const JointsCase& c, const Quat& root_full,
                  const Quat& elbow_full, Outcome outcome) {
  const auto nlerp = [&](const Quat& q) {
    Quaterniond full = E(q);
    if (full.w() < 0) full.coeffs() = -full.coeffs();
    Quaterniond w(Quaterniond::Identity().coeffs() * (1 - c.weight) +
                  full.coeffs() * c.weight);
    return Canonical(w);
  };
  JointsClaim claim;
  claim.outcome = outcome;
  claim.root_correction = nlerp(root_full);
  claim.elbow_correction = nlerp(elbow_full);
  const Affine root = FromFrame(c.root_joint);
  const Affine elbow = FromFrame(c.elbow_joint);
  const Affine end = FromFrame(c.end_joint);
  const Affine root_after = root * Turn(claim.root_correction);
  const Affine elbow_after =
      root_after * (Inverse(root) * elbow) * Turn(claim.elbow_correction);
  Affine end_after = elbow_after * (Inverse(elbow) * end);
  if (c.end_rotation) {
    // A rotation times a uniform scale: its rotation factor is m / k.
    const Matrix3d m = end_after.linear;
    const double det = m.determinant();
    const Matrix3d rotation = m / std::cbrt(det);
    const Quaterniond current(rotation);
    const Quaterniond turn = Quaterniond::Identity().slerp(
        c.weight * c.end_rotation_weight,
        current.conjugate() * E(*c.end_rotation).normalized());
    claim.end_correction = Canonical(turn);
    end_after = end_after * Turn(claim.end_correction);
  }
  claim.root_joint = ToFrame(root_after);
  claim.elbow_joint = ToFrame(elbow_after);
  claim.end_joint = ToFrame(end_after);
  claim.elbow = V(elbow_after.origin);
  claim.end = V(end_after.origin);
  claim.miss_distance = (end_after.origin - E(c.target)).norm();
  const Affine to_root = Inverse(root);
  const Vector3d e = to_root.linear * elbow_after.origin + to_root.origin;
  const Vector3d n = to_root.linear * end_after.origin + to_root.origin;
  claim.elbow_angle_rad = std::atan2(e.cross(n - e).norm(), e.dot(n - e));
  return claim;
}

// The hand-made case every fault starts from: bones 1 and 1 along +x, hinge
// +z, target (1, 1, 0) (a right-angle bend) and pole (0, 5, 0). The elbow
// closes by -pi/2 about z (the end to (1, -1, 0)), then the root turns by
// +pi/2 about z: elbow (0, 1, 0), end (1, 1, 0).
JointsCase Basic(const Affine& parent = {}) {
  JointsCase c = Chain(parent);
  c.target = ModelPoint(c, {1, 1, 0});
  c.pole = ModelPoint(c, {0, 5, 0});
  return c;
}
const Quat kBasicRoot = AxisAngle({0, 0, 1}, kPi / 2);
const Quat kBasicElbow = AxisAngle({0, 0, 1}, -kPi / 2);

JointsClaim BasicAnswer(const JointsCase& c) {
  return Apply(c, kBasicRoot, kBasicElbow, Outcome::kReached);
}

std::string Describe(const Report& r) { return r.FullReport(); }

void ExpectPass(const JointsCase& c, const JointsClaim& claim) {
  const Report r = VerifyJoints({}, c, claim);
  EXPECT_TRUE(r.passed()) << Describe(r);
}

void ExpectFails(const JointsCase& c, const JointsClaim& claim, Check check) {
  const Report r = VerifyJoints({}, c, claim);
  EXPECT_TRUE(r.Failed(check))
      << "expected " << CheckName(check) << "; got " << Describe(r);
}

class JointsVerifierTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { InitLogging("joints_verifier_test", false); }
};

TEST_F(JointsVerifierTest, HandComputedAnswerPasses) {
  const JointsCase c = Basic();
  JointsClaim claim;
  claim.outcome = Outcome::kReached;
  const double h = std::sqrt(0.5);
  claim.root_correction = {0, 0, h, h};
  claim.elbow_correction = {0, 0, -h, h};
  claim.root_joint = {{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, 0}};
  claim.elbow_joint = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 1, 0}};
  claim.end_joint = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}};
  claim.elbow = {0, 1, 0};
  claim.end = {1, 1, 0};
  claim.elbow_angle_rad = kPi / 2;
  ExpectPass(c, claim);
  const Report r = VerifyJoints({}, c, claim);
  EXPECT_EQ(r.expected_outcome, Outcome::kReached);
  EXPECT_NEAR(r.geometry.sum, 2.0, 1e-12);         // d_max
  EXPECT_NEAR(r.geometry.difference, 0.0, 1e-12);  // d_min
  EXPECT_NEAR(r.optimum.miss_distance, 0.0, 1e-12);
}

TEST_F(JointsVerifierTest, MirroredAndScaledParentsGiveTheSameCorrections) {
  Affine mirrored = Linear(Eigen::Vector3d(-1, 1, 1).asDiagonal());
  mirrored.origin = {3, -2, 1};
  const Affine scaled =
      Linear(Eigen::Vector3d(2, 1, 0.5).asDiagonal()) *
      Linear(AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()).matrix());
  for (const Affine& parent : {mirrored, scaled}) {
    const JointsCase c = Basic(parent);
    ExpectPass(c, BasicAnswer(c));
  }
}

TEST_F(JointsVerifierTest, TooFarStraightTowardThePoleSide) {
  JointsCase c = Chain({});
  c.target = {0, 3, 0};
  // Straight: the side it would bend to is z x u = -x, so the pole is there.
  c.pole = {-1, 1, 0};
  const JointsClaim claim =
      Apply(c, AxisAngle({0, 0, 1}, kPi / 2), Quat{}, Outcome::kTooFar);
  ExpectPass(c, claim);
  c.pole = {1, 1, 0};
  ExpectFails(c, claim, Check::kPolePlane);
}

TEST_F(JointsVerifierTest, TargetAtTheRootFoldsTowardThePole) {
  JointsCase c = Chain({});
  c.target = {0, 0, 0};
  c.pole = {0, 0, 3};
  const Quat root = AxisAngle({0, 1, 0}, -kPi / 2);  // x onto z
  const Quat fold = AxisAngle({0, 0, 1}, kPi);
  ExpectPass(c, Apply(c, root, fold, Outcome::kTargetAtRoot));
  ExpectFails(c, Apply(c, Quat{}, fold, Outcome::kTargetAtRoot),
              Check::kClosestPose);
  ExpectFails(c, Apply(c, root, fold, Outcome::kTooClose), Check::kOutcome);
}

TEST_F(JointsVerifierTest, WeightZeroIsTheIdentity) {
  JointsCase c = Basic();
  c.weight = 0.0;
  ExpectPass(c, BasicAnswer(c));
  JointsClaim moved = BasicAnswer(c);
  moved.elbow_correction = kBasicElbow;
  ExpectFails(c, moved, Check::kWeight);
}

TEST_F(JointsVerifierTest, PartialWeightIsReconstructed) {
  JointsCase c = Basic();
  for (double weight : {0.5, 0.1, 0.9}) {
    c.weight = weight;
    ExpectPass(c, BasicAnswer(c));
  }
  // The full corrections returned at weight 0.5: the reconstructed pose
  // overshoots.
  c.weight = 0.5;
  JointsCase full = Basic();
  const Report r = VerifyJoints({}, c, BasicAnswer(full));
  EXPECT_FALSE(r.passed());
  EXPECT_TRUE(r.Failed(Check::kOptimality) || r.Failed(Check::kWeight))
      << Describe(r);
}

TEST_F(JointsVerifierTest, LimitsBindAtTheLimit) {
  JointsCase c = Basic();
  c.elbow_limits = HingeLimits{0.0, 1.0};
  // Bend 1 rad: the end at (1 + cos 1, -sin 1), direction -0.5 rad; the root
  // turns it onto pi/4.
  const Quat root = AxisAngle({0, 0, 1}, kPi / 4 + 0.5);
  const Quat elbow = AxisAngle({0, 0, 1}, -1.0);
  ExpectPass(c, Apply(c, root, elbow, Outcome::kLimited));
  // The limits ignored.
  ExpectFails(c, BasicAnswer(c), Check::kLimits);
  ExpectFails(c, BasicAnswer(c), Check::kOutcome);
  // LIMITED, but short of the limit.
  const Quat short_elbow = AxisAngle({0, 0, 1}, -0.9);
  const Quat short_root = AxisAngle({0, 0, 1}, kPi / 4 + 0.45);
  ExpectFails(c, Apply(c, short_root, short_elbow, Outcome::kLimited),
              Check::kLimits);
}

TEST_F(JointsVerifierTest, TwistTurnsTheChainAboutTheTargetLine) {
  JointsCase c = Basic();
  c.twist_angle_rad = 0.7;
  const Vector3d u = Vector3d(1, 1, 0).normalized();
  const Quat twisted =
      Canonical(Quaterniond(AngleAxisd(0.7, u)) * E(kBasicRoot));
  ExpectPass(c, Apply(c, twisted, kBasicElbow, Outcome::kReached));
  ExpectFails(c, BasicAnswer(c), Check::kPolePlane);
}

TEST_F(JointsVerifierTest, DegeneratePoleTakesTheSmallestTurn) {
  JointsCase c = Basic();
  c.pole = {2, 2, 0};  // on the root -> target line
  ExpectPass(c, BasicAnswer(c));
  const Vector3d u = Vector3d(1, 1, 0).normalized();
  const Quat spun = Canonical(Quaterniond(AngleAxisd(1.0, u)) * E(kBasicRoot));
  ExpectFails(c, Apply(c, spun, kBasicElbow, Outcome::kReached),
              Check::kPolePlane);
}

// A chain rotated, mirrored and skewed (hinge not perpendicular to the
// bones), posed by hand: choose the corrections, then put the target where
// the end lands and the pole at the elbow.
TEST_F(JointsVerifierTest, SkewedHingeUnderAMirroredScaledParent) {
  const Affine parent =
      Linear(Eigen::Vector3d(-1.5, 0.8, 1.2).asDiagonal()) *
      Linear(AngleAxisd(0.4, Vector3d(0.2, -1, 0.5).normalized()).matrix());
  JointsCase c;
  const Affine root = parent;
  const Affine elbow =
      root * Affine{AngleAxisd(0.3, Vector3d::UnitY()).matrix(), {1, 0, 0}};
  c.root_joint = ToFrame(root);
  c.elbow_joint = ToFrame(elbow);
  c.end_joint = ToFrame(elbow * Translation({0.8, 0.1, 0}));
  c.elbow_axis = {0.2, 0.3, 1.0};
  const Quat root_turn = AxisAngle({0.3, 0.2, -1}, 0.8);
  // A closing turn: the opening test below says which sign is.
  Quat elbow_turn = AxisAngle(E(c.elbow_axis), -1.1);
  JointsClaim claim = Apply(c, root_turn, elbow_turn, Outcome::kReached);
  const Affine to_root = Inverse(root);
  const auto root_coords = [&](const Vec3& p) {
    return Vector3d(to_root.linear * E(p) + to_root.origin);
  };
  c.target = claim.end;
  c.pole = V(root.linear * (2.0 * root_coords(claim.elbow)) + root.origin);
  claim = Apply(c, root_turn, elbow_turn, Outcome::kReached);
  const Report r = VerifyJoints({}, c, claim);
  if (r.Failed(Check::kHingeAxis)) {
    // -1.1 was the opening side for this axis; the other sign closes.
    elbow_turn = AxisAngle(E(c.elbow_axis), 1.1);
    claim = Apply(c, root_turn, elbow_turn, Outcome::kReached);
    c.target = claim.end;
    c.pole = V(root.linear * (2.0 * root_coords(claim.elbow)) + root.origin);
    claim = Apply(c, root_turn, elbow_turn, Outcome::kReached);
  }
  ExpectPass(c, claim);
  // The elbow correction about the bone-perpendicular axis instead.
  JointsClaim wrong_axis = claim;
  wrong_axis.elbow_correction = AxisAngle({0, 0, 1}, -1.1);
  ExpectFails(c, wrong_axis, Check::kHingeAxis);
}

TEST_F(JointsVerifierTest, EndRotationAtFullAndHalfWeight) {
  JointsCase c = Basic();
  c.end_rotation = AxisAngle({1, 0, 0}, kPi / 6);
  ExpectPass(c, BasicAnswer(c));
  c.end_rotation_weight = 0.5;
  ExpectPass(c, BasicAnswer(c));
  JointsClaim wrong = BasicAnswer(c);
  wrong.end_correction = AxisAngle({1, 0, 0}, kPi / 6);
  ExpectFails(c, wrong, Check::kEndRotation);
  // An end correction without an end rotation.
  JointsCase plain = Basic();
  ExpectFails(plain, wrong, Check::kEndRotation);
}

// --- Faults on the basic answer -------------------------------------------

TEST_F(JointsVerifierTest, UnnormalisedQuaternion) {
  const JointsCase c = Basic();
  JointsClaim claim = BasicAnswer(c);
  claim.root_correction.z *= 1.001;
  ExpectFails(c, claim, Check::kQuaternion);
}

TEST_F(JointsVerifierTest, NegatedQuaternionBreaksTheSignRule) {
  const JointsCase c = Basic();
  JointsClaim claim = BasicAnswer(c);
  const Quat q = claim.elbow_correction;
  claim.elbow_correction = {-q.x, -q.y, -q.z, -q.w};
  ExpectFails(c, claim, Check::kQuaternion);
}

TEST_F(JointsVerifierTest, WrongRootQuaternionMissesTheTarget) {
  const JointsCase c = Basic();
  const JointsClaim claim = Apply(c, AxisAngle({0, 0, 1}, kPi / 2 + 0.01),
                                  kBasicElbow, Outcome::kReached);
  ExpectFails(c, claim, Check::kOptimality);
  ExpectFails(c, claim, Check::kReachedMiss);
}

TEST_F(JointsVerifierTest, FramesThatAreNotTheCorrections) {
  const JointsCase c = Basic();
  JointsClaim claim = BasicAnswer(c);
  claim.end_joint.x_axis = {0.99, 0.01, 0};
  ExpectFails(c, claim, Check::kFrames);
  claim = BasicAnswer(c);
  claim.elbow = {0, 1.001, 0};
  ExpectFails(c, claim, Check::kFrames);
}

TEST_F(JointsVerifierTest, ElbowCorrectionAboutTheWrongAxis) {
  const JointsCase c = Basic();
  ExpectFails(
      c,
      Apply(c, kBasicRoot, AxisAngle({1, 0, 1}, -kPi / 2), Outcome::kReached),
      Check::kHingeAxis);
}

TEST_F(JointsVerifierTest, ClosingBranchIsCaught) {
  JointsCase c = Basic();
  c.pole = {5, 0, 0};  // the side the closing branch's elbow lies on
  // The elbow turned +pi/2 puts the end on (1, 1, 0) with no root turn.
  ExpectFails(
      c, Apply(c, Quat{}, AxisAngle({0, 0, 1}, kPi / 2), Outcome::kReached),
      Check::kHingeAxis);
}

TEST_F(JointsVerifierTest, WrongSideOfThePole) {
  JointsCase c = Basic();
  c.pole = {5, 0, 0};
  ExpectFails(c, BasicAnswer(c), Check::kPolePlane);
}

TEST_F(JointsVerifierTest, WrongOutcome) {
  const JointsCase c = Basic();
  for (Outcome wrong : {Outcome::kTooFar, Outcome::kLimited,
                        Outcome::kReachedSingular, Outcome::kUnspecified}) {
    JointsClaim claim = BasicAnswer(c);
    claim.outcome = wrong;
    ExpectFails(c, claim, Check::kOutcome);
  }
}

TEST_F(JointsVerifierTest, WrongElbowAngleAndMiss) {
  const JointsCase c = Basic();
  JointsClaim claim = BasicAnswer(c);
  claim.elbow_angle_rad = kPi / 2 + 1e-6;
  ExpectFails(c, claim, Check::kElbowAngle);
  claim = BasicAnswer(c);
  claim.miss_distance = 1e-6;
  ExpectFails(c, claim, Check::kMissDistance);
}

TEST_F(JointsVerifierTest, SoftenDistanceMustBeTheVerifiers) {
  const JointsCase c = Basic();
  JointsClaim claim = BasicAnswer(c);
  claim.soften_distance = 0.1;
  ExpectFails(c, claim, Check::kSoften);
}

TEST_F(JointsVerifierTest, NonFiniteClaimAndInvalidCase) {
  JointsCase c = Basic();
  JointsClaim claim = BasicAnswer(c);
  claim.end.y = std::nan("");
  ExpectFails(c, claim, Check::kFinite);
  // An elbow frame scaled unevenly relative to the root.
  c.elbow_joint.x_axis = {2, 0, 0};
  EXPECT_NE(ValidateJointsCase(c).message().find("elbow_joint"),
            std::string::npos);
  ExpectFails(c, BasicAnswer(Basic()), Check::kCaseValid);
  c = Basic();
  c.elbow_axis = {1, 0, 0};  // parallel to both bones
  EXPECT_NE(ValidateJointsCase(c).message().find("elbow_axis"),
            std::string::npos);
  c = Basic();
  c.weight = 1.5;
  EXPECT_NE(ValidateJointsCase(c).message().find("weight"), std::string::npos);
}

}  // namespace
}  // namespace ik::verify
