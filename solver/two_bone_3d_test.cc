#include "ik/two_bone_3d.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "ik/reach_shaping.h"
#include "ik/two_bone_solver.h"

namespace ik {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / kPi;
// Positions of a reached pose, relative to the limb's size plus |root|.
constexpr double kPositionAccuracy = 1e-12;
constexpr double kAngleTolerance = 1e-12;

Vec3 Add(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 Sub(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 Mul(Vec3 a, double k) { return {a.x * k, a.y * k, a.z * k}; }
double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// Plain norm: the tests use moderate magnitudes except where they say so.
double Norm(Vec3 a) { return std::sqrt(Dot(a, a)); }
double Distance(Vec3 a, Vec3 b) { return Norm(Sub(a, b)); }
Vec3 Unit(Vec3 a) { return Mul(a, 1.0 / Norm(a)); }

// A rotation as three orthonormal columns.
struct Rotation {
  Vec3 c0, c1, c2;
  Vec3 Apply(Vec3 v) const {
    return Add(Add(Mul(c0, v.x), Mul(c1, v.y)), Mul(c2, v.z));
  }
};

// Rotation about unit `axis` by `angle_rad` (Rodrigues).
Rotation AxisAngle(Vec3 axis, double angle_rad) {
  axis = Unit(axis);
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  const auto rotate = [&](Vec3 v) {
    return Add(Add(Mul(v, c), Mul(Cross(axis, v), s)),
               Mul(axis, Dot(axis, v) * (1 - c)));
  };
  return {rotate({1, 0, 0}), rotate({0, 1, 0}), rotate({0, 0, 1})};
}

void ExpectFinite(const Solution3& s) {
  for (double v :
       {s.elbow.x, s.elbow.y, s.elbow.z, s.end.x, s.end.y, s.end.z,
        s.elbow_angle_rad, s.bend_normal.x, s.bend_normal.y, s.bend_normal.z,
        s.miss_distance, s.stretch_factor, s.soften_distance}) {
    ASSERT_TRUE(std::isfinite(v)) << v;
  }
  EXPECT_GE(s.elbow_angle_rad, 0.0);
  EXPECT_LE(s.elbow_angle_rad, kPi);
  EXPECT_NEAR(Norm(s.bend_normal), 1.0, 1e-12);
}

void ExpectBoneLengths(const Limb3& limb, const Solution3& s, double scale,
                       double accuracy) {
  EXPECT_NEAR(Distance(limb.root, s.elbow), limb.upper_length, accuracy);
  EXPECT_NEAR(Distance(s.elbow, s.end), limb.lower_length, accuracy);
}

Solve3Options Softened(double soften) {
  Solve3Options options;
  options.soften = soften;
  return options;
}

Solve3Options Limited(double min_angle_rad, double max_angle_rad) {
  Solve3Options options;
  options.elbow_limits = HingeLimits{min_angle_rad, max_angle_rad};
  return options;
}

Solve3Options Stretched(double max_ratio) {
  Solve3Options options;
  options.stretch = {true, max_ratio};
  return options;
}

// --- The classic triangle (104, 185, 225) in arbitrary planes ---------------

struct PlaneCase {
  std::string name;
  Vec3 root;
  Vec3 axis;
  double angle_rad;
};

class ClassicTriangleTest : public testing::TestWithParam<PlaneCase> {};

TEST_P(ClassicTriangleTest, ElbowAngleSideAndPlane) {
  const PlaneCase& c = GetParam();
  const Rotation r = AxisAngle(c.axis, c.angle_rad);
  const Limb3 limb{c.root, 104, 185};
  const Vec3 target = Add(c.root, r.Apply({225, 0, 0}));
  // The pole lies in the rotated plane, on its +y side, off the line.
  const Vec3 pole = Add(c.root, r.Apply({40, 300, 0}));
  const Solution3 s = SolveTwoBone3(limb, target, pole, {});
  ASSERT_EQ(s.outcome, Outcome::kReached);
  ExpectFinite(s);
  const double size = Norm(c.root) + 289;
  // Interior triangle angle at the elbow 98.3439 deg; the bend is 180 minus
  // that (the tutorial's rounded 98.3425 within its 4-decimal radians).
  const double interior_rad =
      std::acos((104.0 * 104 + 185.0 * 185 - 225.0 * 225) / (2.0 * 104 * 185));
  EXPECT_NEAR(s.elbow_angle_rad, kPi - interior_rad, kAngleTolerance);
  EXPECT_NEAR(s.elbow_angle_rad * kDegPerRad, 180 - 98.3425, 2e-3);
  const double root_rad =
      std::acos((104.0 * 104 + 225.0 * 225 - 185.0 * 185) / (2.0 * 104 * 225));
  const Vec3 u = Unit(Sub(target, c.root));
  const Vec3 upper = Sub(s.elbow, c.root);
  EXPECT_NEAR(std::acos(Dot(upper, u) / Norm(upper)), root_rad, 1e-10);
  // On the pole's side, in the root-target-pole plane.
  const Vec3 w = r.Apply({0, 1, 0});
  EXPECT_GT(Dot(upper, w), 0.0);
  const Vec3 plane_normal = Unit(Cross(Sub(target, c.root), Sub(pole, c.root)));
  EXPECT_NEAR(Dot(upper, plane_normal), 0.0, kPositionAccuracy * size);
  // bend_normal = u x w.
  const Vec3 expected_normal = Cross(u, w);
  EXPECT_NEAR(Distance(s.bend_normal, expected_normal), 0.0, 1e-12);
  ExpectBoneLengths(limb, s, size, kPositionAccuracy * size);
  EXPECT_LT(s.miss_distance, kPositionAccuracy * size);
  EXPECT_LT(Distance(s.end, target), kPositionAccuracy * size);
  EXPECT_EQ(s.stretch_factor, 1.0);
  EXPECT_EQ(s.soften_distance, 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Planes, ClassicTriangleTest,
    testing::Values(PlaneCase{"Identity", {0, 0, 0}, {0, 0, 1}, 0.0},
                    PlaneCase{"AboutZ", {0, 0, 0}, {0, 0, 1}, 2.0},
                    PlaneCase{"AboutX", {1, 2, 3}, {1, 0, 0}, kPi / 2},
                    PlaneCase{"AboutY", {-5, 7, 1}, {0, 1, 0}, -1.1},
                    PlaneCase{"Oblique", {10, -20, 30}, {1, 2, 3}, 0.7},
                    PlaneCase{"Oblique2", {1e4, 1e4, -1e4}, {-3, 1, 5}, 2.9},
                    PlaneCase{"UpsideDown", {0, 0, 0}, {1, 1, 0}, kPi}),
    [](const auto& param_info) { return param_info.param.name; });

// --- Every row of the outcome table ------------------------------------------

struct OutcomeCase {
  std::string name;
  double distance;  // target distance from the root, along the rotated +x
  Outcome outcome;
  double elbow_angle_rad;  // < 0: not checked (reached)
  double miss;             // expected miss distance
};

class Outcome3Test : public testing::TestWithParam<OutcomeCase> {};

TEST_P(Outcome3Test, Row) {
  const OutcomeCase& c = GetParam();
  const Rotation r = AxisAngle({1, -2, 0.5}, 0.9);
  const Limb3 limb{{3, -4, 5}, 104, 185};
  const Vec3 target = Add(limb.root, r.Apply({c.distance, 0, 0}));
  const Vec3 pole = Add(limb.root, r.Apply({50, 50, 0}));
  const Solution3 s = SolveTwoBone3(limb, target, pole, {});
  EXPECT_EQ(s.outcome, c.outcome);
  ExpectFinite(s);
  ExpectBoneLengths(limb, s, 300, 1e-12 * 300);
  if (c.elbow_angle_rad >= 0) {
    EXPECT_NEAR(s.elbow_angle_rad, c.elbow_angle_rad, kAngleTolerance);
  }
  EXPECT_NEAR(s.miss_distance, c.miss, 1e-12 * 300);
  // Every answer's end is on the root -> target ray (or at the fold).
  const Vec3 u = r.Apply({1, 0, 0});
  if (c.outcome != Outcome::kTargetAtRoot) {
    const Vec3 to_end = Sub(s.end, limb.root);
    EXPECT_NEAR(Norm(Cross(to_end, u)), 0.0, 1e-12 * 300);
    EXPECT_GE(Dot(to_end, u), 0.0);
  }
  if (c.outcome == Outcome::kTargetAtRoot) {
    // Folded along the pole direction (the longer upper bone toward it).
    const Vec3 p = Unit(r.Apply({50, 50, 0}));
    EXPECT_NEAR(Distance(s.elbow, Add(limb.root, Mul(p, 104))), 0, 1e-12);
  } else {
    // The bend normal is u x w with w toward the pole.
    EXPECT_NEAR(Distance(s.bend_normal, Cross(u, r.Apply({0, 1, 0}))), 0.0,
                1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Rows, Outcome3Test,
    testing::Values(
        OutcomeCase{"Reached", 200, Outcome::kReached, -1, 0},
        OutcomeCase{"TooFar", 400, Outcome::kTooFar, 0, 400 - 289},
        OutcomeCase{"SingularStretched", 289, Outcome::kReachedSingular, 0, 0},
        OutcomeCase{"SingularFolded", 81, Outcome::kReachedSingular, kPi, 0},
        OutcomeCase{"TooClose", 30, Outcome::kTooClose, kPi, 81 - 30},
        OutcomeCase{"TargetAtRoot", 0, Outcome::kTargetAtRoot, kPi, 81}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(TwoBone3Test, TargetAtRootFoldsAlongThePole) {
  const Limb3 limb{{1, 2, 3}, 3, 1};
  const Solution3 s = SolveTwoBone3(limb, limb.root, {1, 2, 13}, {});
  EXPECT_EQ(s.outcome, Outcome::kTargetAtRoot);
  EXPECT_NEAR(Distance(s.elbow, {1, 2, 6}), 0, 1e-15);
  EXPECT_NEAR(Distance(s.end, {1, 2, 5}), 0, 1e-15);
  EXPECT_EQ(s.elbow_angle_rad, kPi);
  // u = +z (root -> end), w = fallback +x: normal = z x x = +y.
  EXPECT_NEAR(Distance(s.bend_normal, {0, 1, 0}), 0, 1e-15);
  // Pole at the root too: along world +x, w = +z, normal = x x z = -y.
  const Solution3 t = SolveTwoBone3(limb, limb.root, limb.root, {});
  EXPECT_EQ(t.outcome, Outcome::kTargetAtRoot);
  EXPECT_NEAR(Distance(t.elbow, {4, 2, 3}), 0, 1e-15);
  EXPECT_NEAR(Distance(t.bend_normal, {0, -1, 0}), 0, 1e-15);
  // Longer lower bone: the end is opposite the pole, u flips.
  const Limb3 leg{{0, 0, 0}, 1, 3};
  const Solution3 l = SolveTwoBone3(leg, {0, 0, 0}, {0, 0, 5}, {});
  EXPECT_NEAR(Distance(l.elbow, {0, 0, 1}), 0, 1e-15);
  EXPECT_NEAR(Distance(l.end, {0, 0, -2}), 0, 1e-15);
  EXPECT_NEAR(Distance(l.bend_normal, {0, -1, 0}), 0, 1e-15);
}

// --- The degenerate pole and its fallback axis ------------------------------

TEST(TwoBone3Test, DegeneratePoleUsesTheFallbackAxis) {
  const Limb3 limb{{0, 0, 0}, 104, 185};
  const Vec3 target{200, 0, 0};
  // Fallback: +z perpendicular to u = +x is +z.
  for (const Vec3 pole : std::vector<Vec3>{{0, 0, 0},
                                           {200, 0, 0},
                                           {50, 0, 0},
                                           {-70, 0, 0},
                                           {1e6, 0, 0},
                                           {50, 50 * 5e-7, 0}}) {
    const Solution3 s = SolveTwoBone3(limb, target, pole, {});
    ASSERT_EQ(s.outcome, Outcome::kReached);
    EXPECT_GT(s.elbow.z, 0) << pole.x << " " << pole.y;
    EXPECT_EQ(s.elbow.y, 0) << pole.x << " " << pole.y;
    EXPECT_NEAR(Distance(s.bend_normal, {0, -1, 0}), 0, 1e-15);
    // Every degenerate pole gives the same answer.
    const Solution3 reference = SolveTwoBone3(limb, target, {0, 0, 0}, {});
    EXPECT_EQ(s.elbow.x, reference.elbow.x);
    EXPECT_EQ(s.elbow.z, reference.elbow.z);
  }
  // Just above the threshold the pole decides again.
  const Solution3 off = SolveTwoBone3(limb, target, {50, -50 * 2e-6, 0}, {});
  EXPECT_LT(off.elbow.y, 0);
  EXPECT_NEAR(off.elbow.z, 0, 1e-12);
  // u along +-z: the second axis, +x.
  for (double sign : {1.0, -1.0}) {
    const Solution3 s =
        SolveTwoBone3(limb, {0, 0, sign * 200}, {0, 0, sign * 5}, {});
    ASSERT_EQ(s.outcome, Outcome::kReached);
    EXPECT_GT(s.elbow.x, 0);
    EXPECT_EQ(s.elbow.y, 0);
  }
}

// --- No NaN for extremes
// ------------------------------------------------------

TEST(TwoBone3Test, ExtremeInputsGiveFiniteAnswers) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::uniform_int_distribution<int> exponent(-300, 300);
  const double subnormal = std::numeric_limits<double>::denorm_min();
  const std::vector<double> special_lengths = {
      subnormal, 1e-300, 1e-200, 1, 1e200, 1e300, 3 * subnormal};
  for (int i = 0; i < 20000; ++i) {
    const auto magnitude = [&] {
      return i % 7 == 0 ? special_lengths[static_cast<std::size_t>(i / 7) %
                                          special_lengths.size()]
                        : std::ldexp(1.0, exponent(rng) * 3);
    };
    const auto point = [&] {
      const double m = std::min(magnitude(), 1e300);
      return Vec3{unit(rng) * m, unit(rng) * m, unit(rng) * m};
    };
    const Limb3 limb{point(), std::min(magnitude(), 1e300),
                     std::min(magnitude(), 1e300)};
    Vec3 target = point();
    Vec3 pole = point();
    switch (i % 6) {
      case 1:
        target = limb.root;
        break;
      case 2:
        pole = limb.root;
        break;
      case 3:
        pole = target;
        break;
      case 4: {  // on the line, beyond the target
        const Vec3 d = Sub(target, limb.root);
        pole = {limb.root.x + d.x * 0.5, limb.root.y + d.y * 0.5,
                limb.root.z + d.z * 0.5};
        break;
      }
      default:
        break;
    }
    Solve3Options options;
    if (i % 5 == 0) options.stretch = {true, 1.0 + (i % 3)};
    if (i % 5 == 1) options.soften = 0.25 * (i % 4);
    const Solution3 s = SolveTwoBone3(limb, target, pole, options);
    SCOPED_TRACE(i);
    ExpectFinite(s);
    if (HasFatalFailure()) return;
  }
}

TEST(TwoBone3Test, LargeMagnitudesKeepBoneLengths) {
  for (double scale : {1e-300, 1e-150, 1.0, 1e150, 1e300}) {
    const Limb3 limb{{-scale, scale, -scale}, 0.4 * scale, 0.5 * scale};
    const Vec3 target{-0.5 * scale, 1.4 * scale, -0.8 * scale};
    const Solution3 s = SolveTwoBone3(limb, target, {scale, -scale, scale}, {});
    ASSERT_EQ(s.outcome, Outcome::kReached) << scale;
    ExpectFinite(s);
    // Relative accuracy, by coordinate (the plain norm would overflow).
    const auto rel = [scale](double a, double b) {
      return std::abs(a - b) / scale;
    };
    EXPECT_LT(rel(s.end.x, target.x), 1e-14);
    EXPECT_LT(rel(s.end.y, target.y), 1e-14);
    EXPECT_LT(rel(s.end.z, target.z), 1e-14);
    const Vec3 upper = Mul(Sub(s.elbow, limb.root), 1.0 / scale);
    EXPECT_NEAR(Norm(upper), 0.4, 1e-14);
  }
}

// --- Continuity
// ----------------------------------------------------------------

// Distance of `point` from the plane through root, target and pole, computed
// in long double from the rounded inputs (the pole's rounding alone turns a
// pole 1e-7 off the line by ~1e-7 rad, so the ideal plane is no reference).
double OffPlane(Vec3 root, Vec3 target, Vec3 pole, Vec3 point) {
  using L = long double;
  const L ux = L(target.x) - root.x, uy = L(target.y) - root.y,
          uz = L(target.z) - root.z;
  const L px = L(pole.x) - root.x, py = L(pole.y) - root.y,
          pz = L(pole.z) - root.z;
  // n = u x p, normalised.
  const L nx = uy * pz - uz * py, ny = uz * px - ux * pz,
          nz = ux * py - uy * px;
  const L nn = std::sqrt(nx * nx + ny * ny + nz * nz);
  const L qx = L(point.x) - root.x, qy = L(point.y) - root.y,
          qz = L(point.z) - root.z;
  return static_cast<double>((qx * nx + qy * ny + qz * nz) / nn);
}

struct SweepCase {
  std::string name;
  double target_distance;
  double radius_ratio;  // pole distance from the line / distance along it
  double along;         // where along the line the pole circles
};

class PoleSweepTest : public testing::TestWithParam<SweepCase> {};

// The pole circles the root-target line in small steps: the elbow turns with
// it about the line, so it moves at most upper_length * step per step.
TEST_P(PoleSweepTest, ElbowMovesNoMoreThanTheStepAllows) {
  const SweepCase& c = GetParam();
  const Rotation r = AxisAngle({0.3, -1, 0.2}, 1.3);
  const Limb3 limb{{2, 3, -1}, 104, 185};
  const Vec3 u = r.Apply({1, 0, 0}), v = r.Apply({0, 1, 0}),
             n = r.Apply({0, 0, 1});
  const Vec3 target = Add(limb.root, Mul(u, c.target_distance));
  const double radius = std::abs(c.along) * c.radius_ratio;
  constexpr int kSteps = 3600;
  const double step_rad = 2 * kPi / kSteps;
  Solution3 previous;
  for (int i = 0; i <= kSteps; ++i) {
    const double a = i * step_rad;
    const Vec3 pole =
        Add(Add(limb.root, Mul(u, c.along)),
            Add(Mul(v, radius * std::cos(a)), Mul(n, radius * std::sin(a))));
    const Solution3 s = SolveTwoBone3(limb, target, pole, {});
    ExpectFinite(s);
    // Always on the pole's side.
    const Vec3 w = Add(Mul(v, std::cos(a)), Mul(n, std::sin(a)));
    if (s.elbow_angle_rad > 1e-6 && s.elbow_angle_rad < kPi - 1e-6) {
      ASSERT_GT(Dot(Sub(s.elbow, limb.root), w), 0) << i;
    }
    // Bone lengths hold, and the elbow is off the line only along w, even
    // when the pole is barely off the line (w loses digits there).
    ASSERT_NEAR(Distance(limb.root, s.elbow), limb.upper_length, 1e-11) << i;
    ASSERT_NEAR(Distance(s.elbow, s.end), limb.lower_length, 1e-11) << i;
    // The plane itself is ill-conditioned near the line: the elbow's
    // distance from it is bounded by ~upper * eps / sin(pole angle).
    const double plane_accuracy =
        1e-11 + 4 * limb.upper_length * std::numeric_limits<double>::epsilon() /
                    c.radius_ratio;
    ASSERT_NEAR(OffPlane(limb.root, target, pole, s.elbow), 0, plane_accuracy)
        << i;
    if (i > 0) {
      ASSERT_LE(Distance(s.elbow, previous.elbow),
                limb.upper_length * step_rad * (1 + 1e-5))
          << "step " << i;
      ASSERT_LE(Distance(s.end, previous.end), 1e-9) << "step " << i;
    }
    previous = s;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Radii, PoleSweepTest,
    testing::Values(SweepCase{"Wide", 200, 1.0, 100},
                    SweepCase{"Narrow", 200, 1e-3, 100},
                    SweepCase{"Thin", 200, 1e-5, 100},
                    SweepCase{"JustAboveThreshold", 200, 1.5e-6, 100},
                    SweepCase{"BehindTheRoot", 200, 1e-4, -50},
                    SweepCase{"BeyondTheTarget", 200, 1e-2, 1e4},
                    SweepCase{"TooFar", 500, 1e-3, 100},
                    SweepCase{"TooClose", 40, 1e-3, 100}),
    [](const auto& param_info) { return param_info.param.name; });

// A target moving along a ray from reach into the too-close zone (and back
// out) never flips the limb: the bend plane stays put and the elbow moves
// continuously into the fold and out again.
TEST(TwoBone3Test, TooCloseSweepNeverFlips) {
  const Limb3 limb{{1, -2, 3}, 104, 185};
  const Vec3 u = Unit({1, 2, -2});
  const Vec3 pole{0, 50, 90};
  Solution3 previous;
  constexpr double kStep = 0.01;
  bool saw_too_close = false;
  for (int i = 0; i <= 20000; ++i) {
    const double d = 150 - i * kStep * (i < 14000 ? 1 : -1) -
                     (i >= 14000 ? 2 * 14000 * kStep : 0);
    const Vec3 target = Add(limb.root, Mul(u, std::max(d, 1.0)));
    const Solution3 s = SolveTwoBone3(limb, target, pole, {});
    ExpectFinite(s);
    saw_too_close |= s.outcome == Outcome::kTooClose;
    if (i > 0) {
      ASSERT_LT(Distance(s.bend_normal, previous.bend_normal), 1e-12) << i;
      // Near the fold the elbow swings fastest: bounded by sqrt growth.
      ASSERT_LT(Distance(s.elbow, previous.elbow), 5.0) << i;
    }
    previous = s;
  }
  EXPECT_TRUE(saw_too_close);
}

// --- Agreement with the planar solver ----------------------------------------

TEST(TwoBone3Test, AgreesWithThePlanarSolverInTheXyPlane) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coord(-300, 300);
  for (int i = 0; i < 5000; ++i) {
    const Limb2 limb2{{coord(rng), coord(rng)}, 104, 185};
    const Vec2 target2{coord(rng), coord(rng)};
    const Vec2 pole2{coord(rng), coord(rng)};
    const double side = (target2.x - limb2.root.x) * (pole2.y - limb2.root.y) -
                        (target2.y - limb2.root.y) * (pole2.x - limb2.root.x);
    if (std::abs(side) < 1.0) continue;
    // The elbow counter-clockwise of the line is the planar negative bend.
    const Solution2 planar = SolveTwoBone(
        limb2, target2, {.bend = side > 0 ? Bend::kNegative : Bend::kPositive});
    const Limb3 limb3{{limb2.root.x, limb2.root.y, 0}, 104, 185};
    const Solution3 s = SolveTwoBone3(limb3, {target2.x, target2.y, 0},
                                      {pole2.x, pole2.y, 0}, {});
    ASSERT_EQ(s.outcome, planar.outcome) << i;
    if (planar.outcome == Outcome::kTargetAtRoot) continue;
    EXPECT_NEAR(s.elbow.x, planar.pose.elbow.x, 1e-10) << i;
    EXPECT_NEAR(s.elbow.y, planar.pose.elbow.y, 1e-10) << i;
    EXPECT_EQ(s.elbow.z, 0.0) << i;
    EXPECT_NEAR(s.end.x, planar.pose.end.x, 1e-10) << i;
    EXPECT_NEAR(s.end.y, planar.pose.end.y, 1e-10) << i;
    EXPECT_EQ(s.end.z, 0.0) << i;
    EXPECT_NEAR(s.elbow_angle_rad, std::abs(planar.pose.elbow_angle_rad), 1e-10)
        << i;
    EXPECT_NEAR(s.miss_distance, planar.miss_distance, 1e-10) << i;
    // The bend normal is -z for a counter-clockwise elbow... u x w with w
    // counter-clockwise of u is +z.
    EXPECT_NEAR(s.bend_normal.z, side > 0 ? 1.0 : -1.0, 1e-12) << i;
  }
}

// --- Stretch
// --------------------------------------------------------------------

TEST(TwoBone3Test, StretchReachesUpToMaxRatio) {
  const Limb3 limb{{1, 1, 1}, 104, 185};
  const Vec3 u = Unit({2, -1, 2});
  const Vec3 pole{0, 0, 100};
  const Solve3Options stretch = Stretched(1.5);
  // Within max_ratio: reached, straight, bones scaled by d / s.
  const Vec3 target = Add(limb.root, Mul(u, 400));
  const Solution3 s = SolveTwoBone3(limb, target, pole, stretch);
  EXPECT_EQ(s.outcome, Outcome::kReachedSingular);
  EXPECT_NEAR(s.stretch_factor, 400.0 / 289, 1e-15);
  EXPECT_EQ(s.elbow_angle_rad, 0.0);
  EXPECT_LT(s.miss_distance, 1e-12);
  EXPECT_NEAR(Distance(limb.root, s.elbow), 104 * 400.0 / 289, 1e-12);
  EXPECT_NEAR(Distance(s.elbow, s.end), 185 * 400.0 / 289, 1e-12);
  // Exactly at max_ratio: still reached.
  const Solution3 at =
      SolveTwoBone3(limb, Add(limb.root, Mul(u, 1.5 * 289)), pole, stretch);
  EXPECT_EQ(at.outcome, Outcome::kReachedSingular);
  EXPECT_EQ(at.stretch_factor, 1.5);
  // Beyond: too far by d - k s.
  const Solution3 far =
      SolveTwoBone3(limb, Add(limb.root, Mul(u, 500)), pole, stretch);
  EXPECT_EQ(far.outcome, Outcome::kTooFar);
  EXPECT_EQ(far.stretch_factor, 1.5);
  EXPECT_NEAR(far.miss_distance, 500 - 1.5 * 289, 1e-12);
  EXPECT_NEAR(Distance(limb.root, far.end), 1.5 * 289, 1e-12);
  // max_ratio 1 never stretches: the rigid too-far answer.
  const Solution3 rigid = SolveTwoBone3(limb, target, pole, Stretched(1.0));
  const Solution3 plain = SolveTwoBone3(limb, target, pole, {});
  EXPECT_EQ(rigid.outcome, Outcome::kTooFar);
  EXPECT_EQ(rigid.stretch_factor, 1.0);
  EXPECT_NEAR(Distance(rigid.end, plain.end), 0, 1e-12);
}

TEST(TwoBone3Test, StretchNotNeededIsBitIdentical) {
  const Limb3 limb{{1, 1, 1}, 104, 185};
  const Solve3Options stretch = Stretched(2.0);
  for (double d : {0.0, 30.0, 81.0, 200.0, 289.0}) {
    const Vec3 target = Add(limb.root, Mul(Unit({1, 2, 3}), d));
    const Solution3 a = SolveTwoBone3(limb, target, {5, -5, 0}, stretch);
    const Solution3 b = SolveTwoBone3(limb, target, {5, -5, 0}, {});
    EXPECT_EQ(a.outcome, b.outcome) << d;
    EXPECT_EQ(a.elbow.x, b.elbow.x) << d;
    EXPECT_EQ(a.elbow.y, b.elbow.y) << d;
    EXPECT_EQ(a.elbow.z, b.elbow.z) << d;
    EXPECT_EQ(a.end.x, b.end.x) << d;
    EXPECT_EQ(a.end.z, b.end.z) << d;
    EXPECT_EQ(a.stretch_factor, 1.0) << d;
  }
}

// --- Soften
// ---------------------------------------------------------------------

TEST(TwoBone3Test, SoftenAimsAtTheSoftenedTarget) {
  const Limb3 limb{{1, 1, 1}, 104, 185};
  const Vec3 u = Unit({-1, 3, 2});
  const Vec3 pole{0, 0, 100};
  constexpr double kSoften = 0.2;
  for (double d : {100.0, 231.2, 250.0, 289.0, 350.0, 1000.0}) {
    const Vec3 target = Add(limb.root, Mul(u, d));
    const Solution3 s = SolveTwoBone3(limb, target, pole, Softened(kSoften));
    const double aim = SoftenedDistance(kSoften, d, 289);
    EXPECT_NEAR(s.soften_distance, d - aim, 1e-12) << d;
    EXPECT_NEAR(s.miss_distance, d - aim, 1e-10) << d;
    EXPECT_NEAR(Distance(limb.root, s.end), aim, 1e-10) << d;
    EXPECT_LT(Norm(Cross(Sub(s.end, limb.root), u)), 1e-10) << d;
    EXPECT_EQ(s.outcome, Outcome::kReached) << d;  // aim < s always
    EXPECT_GT(s.elbow_angle_rad, 0.0) << d;        // never snaps straight
    ExpectBoneLengths(limb, s, 300, 1e-12 * 300);
    if (d <= 0.8 * 289) {
      EXPECT_EQ(s.soften_distance, 0.0);
    }
  }
  // soften = 0 is bit-identical to no soften.
  const Vec3 target = Add(limb.root, Mul(u, 250));
  const Solution3 a = SolveTwoBone3(limb, target, pole, Softened(0.0));
  const Solution3 b = SolveTwoBone3(limb, target, pole, {});
  EXPECT_EQ(a.elbow.x, b.elbow.x);
  EXPECT_EQ(a.end.y, b.end.y);
  EXPECT_EQ(a.soften_distance, 0.0);
}

TEST(TwoBone3Test, SoftenedEndMovesSmoothly) {
  const Limb3 limb{{0, 0, 0}, 104, 185};
  Solution3 previous;
  constexpr double kStep = 0.05;
  for (int i = 0; i <= 4000; ++i) {
    const double d = 150 + i * kStep;
    const Solution3 s =
        SolveTwoBone3(limb, {d, 0, 0}, {0, 10, 0}, Softened(0.3));
    if (i > 0) {
      ASSERT_LE(Distance(s.end, previous.end), kStep * (1 + 1e-9)) << d;
    }
    previous = s;
  }
}

// --- Elbow limits
// -------------------------------------------------------------

// The distance root -> end at interior bend b, law of cosines.
double LawOfCosinesDistance(double a, double b, double bend_rad) {
  return std::sqrt(a * a + b * b + 2 * a * b * std::cos(bend_rad));
}

// Each target needs the bend `needed_rad`; limits [0.5, 2.0].
struct LimitCase {
  double needed_rad;
  Outcome outcome;
  double bend_rad;  // the answer's
};

TEST(TwoBone3LimitsTest, BindTheBendBothWays) {
  const Limb3 arm{{1, 2, 3}, 2, 1};
  const Vec3 direction = Unit({1, -1, 2});
  const Vec3 pole{6, 7, 0};
  const Solve3Options options = Limited(0.5, 2.0);
  for (const LimitCase& c :
       {LimitCase{2.6, Outcome::kLimited, 2.0},
        LimitCase{0.2, Outcome::kLimited, 0.5},
        LimitCase{1.2, Outcome::kReached, 1.2},
        LimitCase{2.0, Outcome::kReached, 2.0},  // exactly at a limit
        LimitCase{0.5, Outcome::kReached, 0.5}}) {
    const double needed = LawOfCosinesDistance(2, 1, c.needed_rad);
    const Vec3 target = Add(arm.root, Mul(direction, needed));
    const Solution3 s = SolveTwoBone3(arm, target, pole, options);
    EXPECT_EQ(s.outcome, c.outcome) << c.needed_rad;
    EXPECT_NEAR(s.elbow_angle_rad, c.bend_rad, 1e-12) << c.needed_rad;
    // The end on the root -> target ray at the bend's distance; bones kept;
    // the elbow on the pole's side.
    const Vec3 to_end = Sub(s.end, arm.root);
    EXPECT_NEAR(Norm(to_end), LawOfCosinesDistance(2, 1, c.bend_rad), 1e-12);
    EXPECT_LE(Norm(Cross(to_end, direction)), 1e-12);
    EXPECT_NEAR(Distance(s.elbow, arm.root), 2.0, 1e-12);
    EXPECT_NEAR(Distance(s.end, s.elbow), 1.0, 1e-12);
    const Vec3 to_pole = Sub(pole, arm.root);
    const Vec3 pole_side =
        Sub(to_pole, Mul(direction, Dot(to_pole, direction)));
    EXPECT_GT(Dot(Sub(s.elbow, arm.root), pole_side), 0.0);
    EXPECT_NEAR(s.miss_distance, Distance(s.end, target), 1e-15);
  }
}

TEST(TwoBone3LimitsTest, OutOfReachAndAtTheRoot) {
  const Limb3 arm{{0, 0, 0}, 2, 1};
  const Vec3 pole{0, 0, 5};
  // Too far: straight is excluded by a minimum bend, allowed without one.
  Solution3 s = SolveTwoBone3(arm, {4, 0, 0}, pole, Limited(0.5, 3.0));
  EXPECT_EQ(s.outcome, Outcome::kLimited);
  EXPECT_NEAR(s.elbow_angle_rad, 0.5, 1e-12);
  EXPECT_NEAR(s.miss_distance, 4 - LawOfCosinesDistance(2, 1, 0.5), 1e-12);
  s = SolveTwoBone3(arm, {4, 0, 0}, pole, Limited(0.0, 3.0));
  EXPECT_EQ(s.outcome, Outcome::kTooFar);
  // Too close: folding is excluded by a maximum bend.
  s = SolveTwoBone3(arm, {0.5, 0, 0}, pole, Limited(0.0, 3.0));
  EXPECT_EQ(s.outcome, Outcome::kLimited);
  EXPECT_NEAR(s.elbow_angle_rad, 3.0, 1e-12);
  EXPECT_GT(s.end.x, 0.0);
  // At the root: folded, unless the limits exclude it.
  s = SolveTwoBone3(arm, {0, 0, 0}, pole, Limited(0.0, kPi));
  EXPECT_EQ(s.outcome, Outcome::kTargetAtRoot);
  s = SolveTwoBone3(arm, {0, 0, 0}, pole, Limited(0.0, 2.0));
  EXPECT_EQ(s.outcome, Outcome::kLimited);
  EXPECT_NEAR(s.elbow_angle_rad, 2.0, 1e-12);
  EXPECT_NEAR(Norm(s.end), LawOfCosinesDistance(2, 1, 2.0), 1e-12);
}

// Binding limits hold whatever the tolerance and the bones' scales: the pose
// at the limit is built from its bend, not solved for its distance (a large
// tolerance would snap that to straight or folded).
TEST(TwoBone3LimitsTest, HoldUnderLargeTolerancesAndExtremeBones) {
  const Vec3 pole{0, 1, 0};
  struct Case {
    Limb3 arm;
    Vec3 target;
    double tolerance;
    Outcome outcome;
  };
  for (const Case& c :
       {// The target within the tolerance of the root.
        Case{{{0, 0, 0}, 104, 185}, {50, 0, 0}, 60, Outcome::kLimited},
        Case{{{0, 0, 0}, 104, 185}, {0, 0, 0}, 10, Outcome::kLimited},
        // A negligible upper bone: every bend gives the same reach, so the
        // limits move the elbow but not the end (still TOO_CLOSE).
        Case{
            {{0, 0, 0}, 5.84e-307, 185}, {150, 20, -30}, 0, Outcome::kTooClose},
        // A vast lower bone: the target is within the default tolerance
        // (1e-9 of the size) of the root, and so is every reach.
        Case{{{0, 0, 0}, 104, 2.0239551990592764e+267},
             {150, 20, -30},
             0,
             Outcome::kTargetAtRoot}}) {
    Solve3Options options = Limited(0.1, 0.5);
    options.tolerance = c.tolerance;
    const Solution3 s = SolveTwoBone3(c.arm, c.target, pole, options);
    SCOPED_TRACE(c.arm.lower_length);
    EXPECT_EQ(s.outcome, c.outcome);
    EXPECT_GE(s.elbow_angle_rad, 0.1 - 1e-12);
    EXPECT_LE(s.elbow_angle_rad, 0.5 + 1e-12);
    EXPECT_TRUE(std::isfinite(s.miss_distance));
    // Lengths relative to the limb's size, so that a vast limb's squares do
    // not overflow in the test's own arithmetic.
    const double scale = c.arm.upper_length + c.arm.lower_length;
    const auto relative = [scale](Vec3 v) { return Mul(v, 1.0 / scale); };
    EXPECT_NEAR(Distance(relative(s.end), relative(s.elbow)),
                c.arm.lower_length / scale, 1e-12);
    EXPECT_NEAR(Norm(relative(s.end)),
                LawOfCosinesDistance(c.arm.upper_length / scale,
                                     c.arm.lower_length / scale, 0.5),
                1e-12);
  }
}

// Soften at a target within the tolerance of the root says how far short the
// softened aim is, as the planar solver does.
TEST(TwoBone3Test, SoftenAtTheRootReportsItsDistance) {
  const Limb3 arm{{0, 0, 0}, 416, 185};
  Solve3Options options = Softened(0.5);
  options.tolerance = 1e12;
  const Solution3 s = SolveTwoBone3(arm, {1000, 0, 0}, {0, 1, 0}, options);
  EXPECT_EQ(s.outcome, Outcome::kTargetAtRoot);
  // ds = 300.5 of s = 601; aim = ds + da (1 - exp(-(d - ds) / da)).
  const double da = 300.5, ds = 300.5;
  const double aim = ds + da * (1 - std::exp(-(1000 - ds) / da));
  EXPECT_NEAR(s.soften_distance, 1000 - aim, 1e-9);
  EXPECT_NEAR(s.soften_distance, 428.3, 0.05);
}

// Limits that hold leave the answer bit-identical, and they replace soften
// and stretch.
TEST(TwoBone3LimitsTest, HoldingLimitsChangeNothing) {
  const Limb3 arm{{1, 2, 3}, 104, 185};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coord(-400, 400);
  for (int i = 0; i < 500; ++i) {
    const Vec3 target{coord(rng), coord(rng), coord(rng)};
    const Vec3 pole{coord(rng), coord(rng), coord(rng)};
    const Solution3 plain = SolveTwoBone3(arm, target, pole, {});
    Solve3Options all = Limited(0.0, kPi);
    all.soften = 0.5;
    all.stretch = {true, 1.5};
    const Solution3 s = SolveTwoBone3(arm, target, pole, all);
    EXPECT_EQ(s.outcome, plain.outcome);
    EXPECT_EQ(s.elbow.x, plain.elbow.x);
    EXPECT_EQ(s.end.y, plain.end.y);
    EXPECT_EQ(s.elbow_angle_rad, plain.elbow_angle_rad);
    EXPECT_EQ(s.miss_distance, plain.miss_distance);
  }
}

// --- Batch
// ----------------------------------------------------------------------

TEST(TwoBone3BatchTest, MatchesTheScalarSolver) {
  const Limb3 limb{{1, 2, 3}, 104, 185};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coord(-400, 400);
  constexpr std::size_t kN = 500;
  std::vector<double> tx(kN), ty(kN), tz(kN), px(kN), py(kN), pz(kN);
  for (std::size_t i = 0; i < kN; ++i) {
    tx[i] = coord(rng), ty[i] = coord(rng), tz[i] = coord(rng);
    px[i] = coord(rng), py[i] = coord(rng), pz[i] = coord(rng);
  }
  tx[0] = 1, ty[0] = 2, tz[0] = 3;  // at the root
  const Vec3 pole{0, 0, 50};
  for (bool per_target : {false, true}) {
    for (const Solve3Options& options :
         {Solve3Options{}, Stretched(1.4), Softened(0.5), Limited(0.3, 2.2)}) {
      std::vector<Outcome> outcome(kN);
      std::vector<double> ex(kN), ey(kN), ez(kN), nx(kN), ny(kN), nz(kN),
          angle(kN), miss(kN), factor(kN), soft(kN);
      const Batch3Points poles =
          per_target ? Batch3Points{px, py, pz} : Batch3Points{};
      SolveTwoBone3Batch(
          limb, {tx, ty, tz}, pole, poles, options,
          {outcome, ex, ey, ez, nx, ny, nz, angle, miss, factor, soft});
      for (std::size_t i = 0; i < kN; ++i) {
        const Vec3 p = per_target ? Vec3{px[i], py[i], pz[i]} : pole;
        const Solution3 s =
            SolveTwoBone3(limb, {tx[i], ty[i], tz[i]}, p, options);
        ASSERT_EQ(outcome[i], s.outcome) << i;
        EXPECT_EQ(ex[i], s.elbow.x);
        EXPECT_EQ(ey[i], s.elbow.y);
        EXPECT_EQ(ez[i], s.elbow.z);
        EXPECT_EQ(nx[i], s.end.x);
        EXPECT_EQ(ny[i], s.end.y);
        EXPECT_EQ(nz[i], s.end.z);
        EXPECT_EQ(angle[i], s.elbow_angle_rad);
        EXPECT_EQ(miss[i], s.miss_distance);
        EXPECT_EQ(factor[i], s.stretch_factor);
        EXPECT_EQ(soft[i], s.soften_distance);
      }
    }
  }
}

}  // namespace
}  // namespace ik
