// Spatial answers (Verify3): right answers built here by the law of cosines
// in the pole plane (moved onto the nearest elbow limit when they exceed it)
// pass; each planted fault fails naming its check, with
// both Ceres engines.
#include "verify/verifier_3d.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "gtest/gtest.h"
#include "verify/fault_test_util.h"
#include "verify/geometry.h"
#include "verify/logging.h"
#include "verify/verifier.h"
#include "verify_suite/catalogue.h"
#include "verify_suite/random_cases.h"

namespace ik::verify {
namespace {

Vec3 Add(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 Sub(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 Mul(Vec3 a, double k) { return {a.x * k, a.y * k, a.z * k}; }
double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double Len(Vec3 a) { return std::sqrt(Dot(a, a)); }
Vec3 Unit(Vec3 a) { return Mul(a, 1.0 / Len(a)); }

const Vec3 kRoot{1, 2, 3};

Case3 At(Vec3 target_offset, Vec3 pole_offset) {
  Case3 c;
  c.limb = {kRoot, 104, 185};
  c.target = Add(kRoot, target_offset);
  c.pole = Add(kRoot, pole_offset);
  return c;
}

// The answer in the plane (e1 toward the target, e2 toward the pole, or
// `fallback_side` when the pole gives none).
Claim3 Answer(const Case3& c, Vec3 fallback_side = {0, 0, 1}) {
  const double u = c.limb.upper_length, l = c.limb.lower_length, s = u + l;
  const double tol = c.tolerance > 0 ? c.tolerance : 1e-9 * s;
  const Vec3 to_target = Sub(c.target, c.limb.root);
  const Vec3 to_pole = Sub(c.pole, c.limb.root);
  double d = Len(to_target);
  const bool at_root = d <= tol;
  const Vec3 e1 = !at_root                  ? Unit(to_target)
                  : Len(to_pole) > 1e-6 * s ? Unit(to_pole)
                                            : Vec3{1, 0, 0};
  Vec3 side = Sub(to_pole, Mul(e1, Dot(to_pole, e1)));
  if (at_root || Len(side) < 1e-6 * (Len(to_pole) + s)) {
    side = Sub(fallback_side, Mul(e1, Dot(fallback_side, e1)));
  }
  Vec3 e2 = Unit(side);
  e2 = Unit(Sub(e2, Mul(e1, Dot(e2, e1))));
  Claim3 claim;
  claim.stretch_factor = 1.0;
  claim.soften_distance = 0.0;
  double k = 1.0;
  if (c.stretch.enabled && d - s > tol) {
    k = std::min(d / s, c.stretch.max_ratio);
    claim.stretch_factor = k;
  }
  if (c.soften > 0) {
    const double da = c.soften * s, ds = s - da;
    if (d > ds) {
      const double soft = ds + da * (1 - std::exp(-(d - ds) / da));
      claim.soften_distance = d - soft;
      d = soft;
    }
  }
  const double uk = u * k, lk = l * k, sk = uk + lk;
  Vec3 elbow, end;
  if (at_root) {
    claim.outcome = Outcome::kTargetAtRoot;
    elbow = Mul(e1, uk);
    end = Mul(e1, uk - lk);
    claim.elbow_angle_rad = kPi;
  } else if (d - sk > tol) {
    claim.outcome = Outcome::kTooFar;
    elbow = Mul(e1, uk);
    end = Mul(e1, sk);
    claim.elbow_angle_rad = 0;
  } else if (std::abs(d - sk) <= tol) {
    claim.outcome = Outcome::kReachedSingular;
    elbow = Mul(e1, uk);
    end = Mul(e1, sk);
    claim.elbow_angle_rad = 0;
  } else if (std::abs(uk - lk) - d > tol ||
             std::abs(std::abs(uk - lk) - d) <= tol) {
    claim.outcome = std::abs(uk - lk) - d > tol ? Outcome::kTooClose
                                                : Outcome::kReachedSingular;
    const double sign = uk >= lk ? 1 : -1;
    elbow = Mul(e1, sign * uk);
    end = Mul(e1, sign * (uk - lk));
    claim.elbow_angle_rad = kPi;
  } else {
    claim.outcome = Outcome::kReached;
    const double a = (uk * uk + d * d - lk * lk) / (2 * d);
    const double h = std::sqrt(uk * uk - a * a);
    elbow = Add(Mul(e1, a), Mul(e2, h));
    end = Mul(e1, d);
    claim.elbow_angle_rad =
        std::acos((d * d - uk * uk - lk * lk) / (2 * uk * lk));
  }
  if (c.elbow_limits &&
      (claim.elbow_angle_rad < c.elbow_limits->min_angle_rad - 1e-12 ||
       claim.elbow_angle_rad > c.elbow_limits->max_angle_rad + 1e-12)) {
    // The pose at the nearest limit, end on e1 at the law of cosines'
    // distance; LIMITED when that moves the end by more than tol.
    const double bend =
        std::clamp(claim.elbow_angle_rad, c.elbow_limits->min_angle_rad,
                   c.elbow_limits->max_angle_rad);
    const double reach = std::sqrt(u * u + l * l + 2 * u * l * std::cos(bend));
    const double a = (u * u + reach * reach - l * l) / (2 * reach);
    if (std::abs(reach - Len(end)) > tol) claim.outcome = Outcome::kLimited;
    elbow = Add(Mul(e1, a), Mul(e2, std::sqrt(std::max(0.0, u * u - a * a))));
    end = Mul(e1, reach);
    claim.elbow_angle_rad = bend;
  }
  claim.elbow = Add(c.limb.root, elbow);
  claim.end = Add(c.limb.root, end);
  claim.bend_normal = Cross(e1, e2);
  claim.miss_distance = Len(Sub(claim.end, c.target));
  return claim;
}

// Rotates p about the line through `origin` along unit `axis`.
Vec3 Rotate(Vec3 p, Vec3 origin, Vec3 axis, double angle) {
  const Vec3 v = Sub(p, origin);
  const Vec3 r =
      Add(Add(Mul(v, std::cos(angle)), Mul(Cross(axis, v), std::sin(angle))),
          Mul(axis, Dot(axis, v) * (1 - std::cos(angle))));
  return Add(origin, r);
}

struct Fault3 {
  const char* name;
  Case3 c;
  std::function<void(const Case3&, Claim3&)> corrupt;  // null: only passes
  Check expected;
};

const Case3 kReached = At({100, 120, 80}, {0, 0, 200});
const Case3 kTooFar = At({300, 100, 50}, {0, 50, 0});
const Case3 kTooClose = At({30, 20, 10}, {0, 0, 10});
const Case3 kAtRoot = At({0, 0, 0}, {0, 100, 0});
const Case3 kAtRootPoleAtRoot = At({0, 0, 0}, {0, 0, 0});
const Case3 kPoleOnLine = At({100, 120, 80}, {200, 240, 160});
const Case3 kPoleAtRoot = At({100, 120, 80}, {0, 0, 0});
const Case3 kPoleAtTarget = At({100, 120, 80}, {100, 120, 80});
const Case3 kPoleBehindRoot = At({100, 120, 80}, {-50, -60, -40});

Case3 Stretched(Case3 c, double ratio) {
  c.stretch = {true, ratio};
  return c;
}
Case3 Softened(Case3 c, double soften) {
  c.soften = soften;
  return c;
}

const Case3 kStretch = Stretched(At({400, 0, 0}, {0, 1, 0}), 1.5);
const Case3 kStretchBeyond = Stretched(At({0, 500, 100}, {1, 0, 0}), 1.2);
const Case3 kSoften = Softened(At({0, 0, 280}, {5, 5, 0}), 0.1);

Case3 Limited(Case3 c, double min_rad, double max_rad, double tolerance = 0) {
  c.elbow_limits = HingeLimits{min_rad, max_rad};
  c.tolerance = tolerance;
  return c;
}

// The reached target bends by ~1.95 rad: [0.5, 1.0] binds at max.
const Case3 kLimitedMax = Limited(kReached, 0.5, 1.0);
const Case3 kLimitedMin = Limited(kReached, 2.5, kPi);
const Case3 kLimitsAllow = Limited(kReached, 0.5, 2.5);
const Case3 kLimitedAtRoot = Limited(kAtRoot, 0.0, 2.5);
// 0.5 beyond the reach at the limit 1.2 rad, within a tolerance of 1.
const double kReachAt1_2 = std::sqrt(104.0 * 104.0 + 185.0 * 185.0 +
                                     2.0 * 104.0 * 185.0 * std::cos(1.2));
const Case3 kWithinTolerance =
    Limited(At({kReachAt1_2 + 0.5, 0, 0}, {0, 0, 200}), 1.2, 2.0, 1.0);

// The claim turned in its bend plane about the root: bend and lengths kept,
// the end off the root -> target ray.
void TurnInPlane(const Case3& c, Claim3& claim) {
  claim.elbow = Rotate(claim.elbow, c.limb.root, claim.bend_normal, 0.01);
  claim.end = Rotate(claim.end, c.limb.root, claim.bend_normal, 0.01);
  claim.miss_distance = Len(Sub(claim.end, c.target));
}

std::vector<Fault3> Faults() {
  return {
      {"reached", kReached, nullptr, Check::kPolePlane},
      {"too_far", kTooFar, nullptr, Check::kPolePlane},
      {"too_close", kTooClose, nullptr, Check::kPolePlane},
      {"target_at_root_along_pole", kAtRoot, nullptr, Check::kPolePlane},
      {"target_and_pole_at_root", kAtRootPoleAtRoot, nullptr,
       Check::kPolePlane},
      {"pole_on_the_line", kPoleOnLine, nullptr, Check::kPolePlane},
      {"pole_at_root", kPoleAtRoot, nullptr, Check::kPolePlane},
      {"pole_at_target", kPoleAtTarget, nullptr, Check::kPolePlane},
      {"pole_on_the_line_behind_root", kPoleBehindRoot, nullptr,
       Check::kPolePlane},
      {"stretch", kStretch, nullptr, Check::kStretch},
      {"stretch_beyond_max_ratio", kStretchBeyond, nullptr, Check::kStretch},
      {"soften", kSoften, nullptr, Check::kSoften},
      {"elbow_off_the_pole_plane", kReached,
       [](const Case3& c, Claim3& claim) {
         const Vec3 axis = Unit(Sub(c.target, c.limb.root));
         claim.elbow = Rotate(claim.elbow, c.limb.root, axis, 0.01);
         claim.bend_normal = Rotate(claim.bend_normal, {0, 0, 0}, axis, 0.01);
       },
       Check::kPolePlane},
      {"elbow_on_the_far_side_of_the_pole", kReached,
       [](const Case3& c, Claim3& claim) {
         const Vec3 axis = Unit(Sub(c.target, c.limb.root));
         claim.elbow = Rotate(claim.elbow, c.limb.root, axis, kPi);
         claim.bend_normal = Mul(claim.bend_normal, -1);
       },
       Check::kPolePlane},
      {"wrong_elbow_angle", kReached,
       [](const Case3&, Claim3& claim) { claim.elbow_angle_rad += 1e-6; },
       Check::kElbowAngle},
      {"supplementary_elbow_angle", kReached,
       [](const Case3&, Claim3& claim) {
         claim.elbow_angle_rad = kPi - claim.elbow_angle_rad;
       },
       Check::kElbowAngle},
      {"negative_elbow_angle_on_straight", kTooFar,
       [](const Case3&, Claim3& claim) {
         claim.elbow_angle_rad = -0.0 - 1e-300;
       },
       Check::kElbowAngle},
      {"non_unit_bend_normal", kReached,
       [](const Case3&, Claim3& claim) {
         claim.bend_normal = Mul(claim.bend_normal, 1.001);
       },
       Check::kBendNormal},
      {"flipped_bend_normal", kTooFar,
       [](const Case3&, Claim3& claim) {
         claim.bend_normal = Mul(claim.bend_normal, -1);
       },
       Check::kBendNormal},
      {"bend_normal_along_the_limb", kPoleOnLine,
       [](const Case3& c, Claim3& claim) {
         claim.bend_normal = Unit(Sub(c.target, c.limb.root));
       },
       Check::kBendNormal},
      {"upper_bone_too_long", kReached,
       [](const Case3& c, Claim3& claim) {
         claim.elbow =
             Add(claim.elbow, Mul(Unit(Sub(claim.elbow, c.limb.root)), 1e-6));
       },
       Check::kBoneLengths},
      {"unstretched_bones_on_stretch", kStretch,
       [](const Case3& c, Claim3& claim) {
         Case3 rigid = c;
         rigid.stretch = {};
         claim = Answer(rigid);
         claim.stretch_factor = 1.5;
       },
       Check::kBoneLengths},
      {"wrong_stretch_factor_3d", kStretch,
       [](const Case3&, Claim3& claim) { *claim.stretch_factor *= 1.001; },
       Check::kStretch},
      {"soften_ignored_3d", kSoften,
       [](const Case3& c, Claim3& claim) {
         Case3 rigid = c;
         rigid.soften = 0;
         claim = Answer(rigid);
       },
       Check::kSoften},
      {"too_far_reported_reached", kTooFar,
       [](const Case3&, Claim3& claim) { claim.outcome = Outcome::kReached; },
       Check::kReachedMiss},
      {"limited_in_3d", kReached,
       [](const Case3&, Claim3& claim) { claim.outcome = Outcome::kLimited; },
       Check::kOutcome},
      {"too_close_not_folded", kTooClose,
       [](const Case3& c, Claim3& claim) {
         // A pose in the plane with the elbow bent by 3 rad instead of pi.
         const Vec3 e1 = Unit(Sub(c.target, c.limb.root));
         const Vec3 n = claim.bend_normal;
         const Vec3 upper = Sub(claim.elbow, c.limb.root);
         const Vec3 lower_dir = Rotate(Unit(upper), {0, 0, 0}, n, -3.0);
         claim.end = Add(claim.elbow, Mul(lower_dir, c.limb.lower_length));
         claim.elbow_angle_rad = 3.0;
         claim.miss_distance = Len(Sub(claim.end, c.target));
         (void)e1;
       },
       Check::kClosestPose},
      {"miss_distance_wrong_3d", kTooFar,
       [](const Case3&, Claim3& claim) { claim.miss_distance += 1e-3; },
       Check::kMissDistance},
      {"limited_at_max", kLimitedMax, nullptr, Check::kLimits},
      {"limited_at_min", kLimitedMin, nullptr, Check::kLimits},
      {"limits_allow", kLimitsAllow, nullptr, Check::kLimits},
      {"limited_at_root_along_pole", kLimitedAtRoot, nullptr, Check::kLimits},
      {"reached_within_tolerance_of_a_limit", kWithinTolerance, nullptr,
       Check::kLimits},
      {"limited_bend_outside_the_limits", kLimitedMax,
       [](const Case3& c, Claim3& claim) {
         claim = Answer(Limited(c, 0.5, 1.05));
       },
       Check::kLimits},
      {"limited_at_the_far_limit", kLimitedMax,
       [](const Case3& c, Claim3& claim) {
         claim = Answer(Limited(c, 0.5, 0.5));
       },
       Check::kLimits},
      {"limited_at_the_far_limit_not_closest", kLimitedMax,
       [](const Case3& c, Claim3& claim) {
         claim = Answer(Limited(c, 0.5, 0.5));
       },
       Check::kOptimality},
      {"limited_end_off_the_ray", kLimitedMax, TurnInPlane, Check::kLimits},
      {"limited_at_root_end_off_the_pole", kLimitedAtRoot, TurnInPlane,
       Check::kLimits},
      {"limits_ignored", kLimitedMax,
       [](const Case3&, Claim3& claim) { claim = Answer(kReached); },
       Check::kLimits},
      {"limited_reported_as_reached", kLimitedMax,
       [](const Case3&, Claim3& claim) { claim.outcome = Outcome::kReached; },
       Check::kOutcome},
      {"limited_although_the_pose_fits", kLimitsAllow,
       [](const Case3&, Claim3& claim) { claim.outcome = Outcome::kLimited; },
       Check::kOutcome},
      {"limited_although_within_tolerance_of_a_limit", kWithinTolerance,
       [](const Case3&, Claim3& claim) { claim.outcome = Outcome::kLimited; },
       Check::kOutcome},
      {"reached_beyond_tolerance_of_a_limit",
       Limited(kWithinTolerance, 1.2, 2.0, 0.25),
       [](const Case3&, Claim3& claim) { claim.outcome = Outcome::kReached; },
       Check::kOutcome},
      {"nan_elbow", kReached,
       [](const Case3&, Claim3& claim) { claim.elbow.z = std::nan(""); },
       Check::kFinite},
  };
}

void PrintTo(const Fault3& fault, std::ostream* out) { *out << fault.name; }

using Param = std::tuple<Fault3, Engine>;

class Verify3dFaultTest : public ::testing::TestWithParam<Param> {
 protected:
  static void SetUpTestSuite() { InitLogging("verifier_3d_test"); }
};

TEST_P(Verify3dFaultTest, RightPassesFaultFailsForTheRightReason) {
  const auto& [fault, engine] = GetParam();
  const VerifierOptions options = fault_test::OptionsFor(engine);
  const Claim3 right = Answer(fault.c);
  const Report before = Verify3(options, fault.c, right);
  ASSERT_TRUE(before.passed()) << before.FullReport();
  if (!fault.corrupt) return;
  Claim3 wrong = right;
  fault.corrupt(fault.c, wrong);
  fault_test::ExpectFailsFor(Verify3(options, fault.c, wrong), fault.expected);
}

INSTANTIATE_TEST_SUITE_P(Faults, Verify3dFaultTest,
                         ::testing::Combine(::testing::ValuesIn(Faults()),
                                            fault_test::BothEngines()),
                         fault_test::FaultAndEngineName());

// A degenerate pole leaves the side to the solver: any side passes, as long
// as the claim is consistent.
TEST(Verify3dTest, DegeneratePoleAcceptsAnyConsistentSide) {
  for (Vec3 side : {Vec3{0, 0, 1}, Vec3{0, 1, 0}, Vec3{1, -1, 0.5}}) {
    const Report r = Verify3({}, kPoleOnLine, Answer(kPoleOnLine, side));
    EXPECT_TRUE(r.passed()) << r.FullReport();
  }
}

// A pole just off the line is not degenerate: the side is the pole's.
TEST(Verify3dTest, PoleJustOffTheLineDecidesTheSide) {
  Case3 c = kPoleOnLine;
  c.pole = Add(c.pole, Mul(Unit(Cross({100, 120, 80}, {0, 0, 1})), 1e-2));
  const Claim3 right = Answer(c);
  const Report r = Verify3({}, c, right);
  EXPECT_TRUE(r.passed()) << r.FullReport();
  Claim3 flipped = right;
  const Vec3 axis = Unit(Sub(c.target, c.limb.root));
  flipped.elbow = Rotate(flipped.elbow, c.limb.root, axis, kPi);
  flipped.bend_normal = Mul(flipped.bend_normal, -1);
  EXPECT_TRUE(Verify3({}, c, flipped).Failed(Check::kPolePlane));
}

class Catalogue3dTest : public ::testing::TestWithParam<NamedCase3> {};

TEST_P(Catalogue3dTest, RightAnswerPasses) {
  for (Engine engine : fault_test::kBothEngines) {
    const Report r = Verify3(fault_test::OptionsFor(engine), GetParam().c,
                             Answer(GetParam().c));
    EXPECT_TRUE(r.passed()) << r.FullReport();
  }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, Catalogue3dTest,
                         ::testing::ValuesIn(Catalogue3()),
                         fault_test::ParamName());

TEST(Verify3dTest, RandomCasesPass) {
  for (const NamedCase3& named : RandomCases3(300, 7)) {
    const Report r = Verify3({}, named.c, Answer(named.c));
    EXPECT_TRUE(r.passed()) << named.name << ": " << r.FullReport();
  }
}

TEST(Verify3dTest, BadCasesFailCaseValid) {
  Case3 c = kReached;
  c.pole.y = std::nan("");
  EXPECT_TRUE(Verify3({}, c, Claim3{}).Failed(Check::kCaseValid));
  c = kReached;
  c.soften = 2;
  EXPECT_NE(ValidateCase3(c).message().find("soften"), std::string::npos);
  c = Stretched(kReached, 0.5);
  EXPECT_NE(ValidateCase3(c).message().find("stretch.max_ratio"),
            std::string::npos);
  c = Limited(kReached, 2.0, 1.0);
  EXPECT_NE(ValidateCase3(c).message().find("elbow_limits"), std::string::npos);
  c = Limited(kReached, 0.0, 4.0);
  EXPECT_NE(ValidateCase3(c).message().find("elbow_limits"), std::string::npos);
  c = Softened(Limited(kReached, 0.0, 1.0), 0.5);
  EXPECT_NE(ValidateCase3(c).message().find("elbow_limits cannot"),
            std::string::npos);
}

}  // namespace
}  // namespace ik::verify
