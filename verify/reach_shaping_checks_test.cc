// The checks of joint limits, stretch, soften (planar) and spatial
// limbs with a pole. Right answers are built here, independently of the
// verifier (brute-force edge scans for limits, the law of cosines in the pole
// plane for 3D, the soft-IK formula written again for soften) or by the
// rigid analytic solver where the feature reduces to it; each passes, and
// each planted fault fails naming its check, with both Ceres engines.
#include "verify/reach_shaping_checks.h"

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
#include "verify/verifier_3d.h"
#include "verify_suite/catalogue.h"
#include "verify_suite/in_process_source.h"
#include "verify_suite/random_cases.h"

namespace ik::verify {
namespace {

using fault_test::RecomputeMiss;
using fault_test::Repose;
using fault_test::SetAngles;

const Limb kClassic{{0, 0}, 104, 185};

Case At(Vec2 target, Bend bend = Bend::kPositive) {
  Case c;
  c.limb = kClassic;
  c.target = target;
  c.bend = bend;
  return c;
}

Case WithLimits(Case c, double smin, double smax, double emin, double emax) {
  c.limits = JointLimits{smin, smax, emin, emax};
  return c;
}

Case WithStretch(Case c, double max_ratio) {
  c.stretch = {true, max_ratio};
  return c;
}

Case WithSoften(Case c, double soften) {
  c.soften = soften;
  return c;
}

Case Rigid(Case c) {
  c.limits.reset();
  c.stretch = {};
  c.soften = 0.0;
  return c;
}

// The best pose within the limits by brute force: each edge of the box
// sampled densely, the best sample refined by golden-section search.
Claim LimitedByEdgeScan(const Case& c) {
  const JointLimits& l = *c.limits;
  const auto miss = [&](double s, double e) {
    return Distance(ForwardKinematics(c.limb, s, e).end, c.target);
  };
  double best_miss = 1e300, best_s = 0, best_e = 0;
  for (int edge = 0; edge < 4; ++edge) {
    const bool vary_shoulder = edge < 2;
    const double lo = vary_shoulder ? l.shoulder_min_rad : l.elbow_min_rad;
    const double hi = vary_shoulder ? l.shoulder_max_rad : l.elbow_max_rad;
    const double fixed =
        vary_shoulder ? (edge == 0 ? l.elbow_min_rad : l.elbow_max_rad)
                      : (edge == 2 ? l.shoulder_min_rad : l.shoulder_max_rad);
    const auto f = [&](double v) {
      return vary_shoulder ? miss(v, fixed) : miss(fixed, v);
    };
    const int n = 20000;
    int best_i = 0;
    double best_f = 1e300;
    for (int i = 0; i <= n; ++i) {
      const double v = lo + (hi - lo) * i / n;
      if (f(v) < best_f) best_f = f(v), best_i = i;
    }
    double a = lo + (hi - lo) * std::max(0, best_i - 1) / n;
    double b = lo + (hi - lo) * std::min(n, best_i + 1) / n;
    const double g = (std::sqrt(5.0) - 1) / 2;
    for (int k = 0; k < 200; ++k) {
      const double x1 = b - g * (b - a), x2 = a + g * (b - a);
      if (f(x1) < f(x2))
        b = x2;
      else
        a = x1;
    }
    for (double v : {lo, hi, 0.5 * (a + b)}) {
      if (f(v) < best_miss) {
        best_miss = f(v);
        best_s = vary_shoulder ? v : fixed;
        best_e = vary_shoulder ? fixed : v;
      }
    }
  }
  Claim claim;
  claim.outcome = Outcome::kLimited;
  Repose(c, claim, WrapAngle(best_s), best_e);
  claim.reports_other_pose = true;
  claim.stretch_factor = 1.0;
  claim.soften_distance = 0.0;
  return claim;
}

// The rigid solver's answer, or its mirror pose.
Claim RigidAnswer(const Case& c, bool mirror = false) {
  Claim claim = AnalyticClaim(Rigid(c));
  if (mirror) claim.pose = *claim.other_pose;
  // other_pose is unspecified with limits (not checked); without, kept.
  if (c.limits) claim.other_pose.reset();
  return claim;
}

Claim StretchedAnswer(const Case& c) {
  const Vec2 o{c.target.x - c.limb.root.x, c.target.y - c.limb.root.y};
  const double d = std::hypot(o.x, o.y);
  const double s = c.limb.upper_length + c.limb.lower_length;
  const double k = std::min(d / s, c.stretch.max_ratio);
  Case scaled = Rigid(c);
  scaled.limb.upper_length *= k;
  scaled.limb.lower_length *= k;
  Claim claim;
  claim.outcome =
      d - k * s <= 1e-9 * s ? Outcome::kReachedSingular : Outcome::kTooFar;
  SetAngles(scaled, claim.pose, std::atan2(o.y, o.x), 0.0);
  RecomputeMiss(c, claim);
  claim.reports_other_pose = true;
  claim.stretch_factor = k;
  claim.soften_distance = 0.0;
  return claim;
}

Claim SoftenedAnswer(const Case& c) {
  const Vec2 o{c.target.x - c.limb.root.x, c.target.y - c.limb.root.y};
  const double d = std::hypot(o.x, o.y);
  const double s = c.limb.upper_length + c.limb.lower_length;
  const double da = c.soften * s, ds = s - da;
  const double ds_target =
      d <= ds ? d : ds + da * (1 - std::exp(-(d - ds) / da));
  Case aimed = Rigid(c);
  if (d > ds_target)
    aimed.target = {c.limb.root.x + o.x * ds_target / d,
                    c.limb.root.y + o.y * ds_target / d};
  Claim claim = AnalyticClaim(aimed);
  claim.other_pose.reset();
  claim.reports_other_pose = true;
  RecomputeMiss(c, claim);
  claim.soften_distance = d - ds_target;
  return claim;
}

using Builder = std::function<Claim(const Case&)>;

struct Fault {
  const char* name;
  Case c;
  Builder right;
  std::function<void(const Case&, Claim&)> corrupt;  // null: only "passes"
  Check expected;
};

const Case kReachable = At({150, 160});
// Reached poses have |elbow| ~1.49: [-0.3, 0.3] excludes both bends.
const Case kBothExcluded = WithLimits(kReachable, -kPi, kPi, -0.3, 0.3);
const Case kAtRootLimited = WithLimits(At({0, 0}), -kPi, kPi, -1.0, 1.0);
const Case kTooFarShoulderLimited =
    WithLimits(At({400, 30}), 0.5, 1.0, -kPi, kPi);
const Case kTooFarWithinLimits = WithLimits(At({400, 30}), -1, 1, -0.1, 0.1);
const Case kMirrorOnly = WithLimits(kReachable, -kPi, kPi, -kPi, 0.0);

// The limit exactly at the reached pose's elbow angle.
Case TouchingLimit() {
  const Claim free = AnalyticClaim(kReachable);
  return WithLimits(kReachable, -kPi, kPi, free.pose.elbow_angle_rad - 0.5,
                    free.pose.elbow_angle_rad);
}

const Case kStretchWithin = WithStretch(At({400, 0}), 1.5);
const Case kStretchAtMax = WithStretch(At({361.25, 0}), 1.25);  // 1.25 s
const Case kStretchBeyond = WithStretch(At({500, 100}), 1.2);
const Case kStretchNotNeeded = WithStretch(kReachable, 2.0);
const Case kSoftenNearFull = WithSoften(At({280, 0}), 0.1);
const Case kSoftenOne = WithSoften(kReachable, 1.0);
const Case kSoftenInactive = WithSoften(At({100, 50}), 0.2);
const Case kSoftenTooFar = WithSoften(At({400, 30}), 0.1);

std::vector<Fault> Faults() {
  const Builder limited = LimitedByEdgeScan;
  const Builder rigid = [](const Case& c) { return RigidAnswer(c); };
  const Builder mirror = [](const Case& c) { return RigidAnswer(c, true); };
  const Builder stretched = StretchedAnswer;
  const Builder softened = SoftenedAnswer;
  return {
      {"both_bends_excluded", kBothExcluded, limited, nullptr, Check::kLimits},
      {"target_at_root_limited", kAtRootLimited, limited, nullptr,
       Check::kLimits},
      {"too_far_shoulder_limited", kTooFarShoulderLimited, limited, nullptr,
       Check::kLimits},
      {"too_far_within_limits", kTooFarWithinLimits, rigid, nullptr,
       Check::kLimits},
      {"limit_touches_solution", TouchingLimit(), rigid, nullptr,
       Check::kLimits},
      {"mirror_within_limits", kMirrorOnly, mirror, nullptr, Check::kLimits},
      {"limited_pose_violates_limit", kBothExcluded, limited,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, claim.pose.shoulder_angle_rad,
                claim.pose.elbow_angle_rad > 0 ? 0.3 + 1e-9 : -0.3 - 1e-9);
       },
       Check::kLimits},
      {"limited_pose_not_optimal", kBothExcluded, limited,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, claim.pose.shoulder_angle_rad + 0.05,
                claim.pose.elbow_angle_rad);
       },
       Check::kOptimality},
      {"limited_pose_not_optimal_at_root", kAtRootLimited, limited,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, claim.pose.shoulder_angle_rad, 0.5);
       },
       Check::kOptimality},
      {"limited_although_reachable", TouchingLimit(), rigid,
       [](const Case&, Claim& claim) { claim.outcome = Outcome::kLimited; },
       Check::kOutcome},
      {"unlimited_answer_ignores_limits", kBothExcluded, limited,
       [](const Case& c, Claim& claim) { claim = RigidAnswer(c); },
       Check::kLimits},
      {"mirror_although_requested_fits", TouchingLimit(), rigid,
       [](const Case& c, Claim& claim) { claim = RigidAnswer(c, true); },
       Check::kLimits},
      {"limited_in_shoulder_ignored", kTooFarShoulderLimited, limited,
       [](const Case& c, Claim& claim) { claim = RigidAnswer(c); },
       Check::kLimits},
      {"stretch_within_ratio", kStretchWithin, stretched, nullptr,
       Check::kStretch},
      {"stretch_at_exactly_max_ratio", kStretchAtMax, stretched, nullptr,
       Check::kStretch},
      {"stretch_beyond_max_ratio", kStretchBeyond, stretched, nullptr,
       Check::kStretch},
      {"stretch_not_needed", kStretchNotNeeded, rigid, nullptr,
       Check::kStretch},
      {"wrong_stretch_factor", kStretchWithin, stretched,
       [](const Case&, Claim& claim) { *claim.stretch_factor *= 1.01; },
       Check::kStretch},
      {"stretch_ignored", kStretchWithin, stretched,
       [](const Case& c, Claim& claim) { claim = AnalyticClaim(Rigid(c)); },
       Check::kStretch},
      {"stretch_factor_without_stretching", kStretchNotNeeded, rigid,
       [](const Case&, Claim& claim) { claim.stretch_factor = 1.1; },
       Check::kStretch},
      {"stretch_beyond_reported_singular", kStretchBeyond, stretched,
       [](const Case&, Claim& claim) {
         claim.outcome = Outcome::kReachedSingular;
       },
       Check::kReachedMiss},
      {"stretched_but_bent", kStretchWithin, stretched,
       [](const Case& c, Claim& claim) {
         Case scaled = Rigid(c);
         scaled.limb.upper_length *= *claim.stretch_factor;
         scaled.limb.lower_length *= *claim.stretch_factor;
         SetAngles(scaled, claim.pose, claim.pose.shoulder_angle_rad, 0.01);
         RecomputeMiss(c, claim);
       },
       Check::kReachedMiss},
      {"soften_near_full_extension", kSoftenNearFull, softened, nullptr,
       Check::kSoften},
      {"soften_one", kSoftenOne, softened, nullptr, Check::kSoften},
      {"soften_inactive", kSoftenInactive, softened, nullptr, Check::kSoften},
      {"soften_too_far", kSoftenTooFar, softened, nullptr, Check::kSoften},
      {"soften_ignored", kSoftenNearFull, softened,
       [](const Case& c, Claim& claim) {
         claim = AnalyticClaim(Rigid(c));
         claim.other_pose.reset();
       },
       Check::kSoften},
      {"soften_ignored_but_distance_reported", kSoftenNearFull, softened,
       [](const Case& c, Claim& claim) {
         const double reported = *claim.soften_distance;
         claim = AnalyticClaim(Rigid(c));
         claim.soften_distance = reported;
       },
       Check::kSoften},
      {"wrong_soften_distance", kSoftenOne, softened,
       [](const Case&, Claim& claim) { *claim.soften_distance += 1e-6; },
       Check::kSoften},
      {"miss_to_the_softened_target", kSoftenNearFull, softened,
       [](const Case&, Claim& claim) {
         claim.miss_distance -= *claim.soften_distance;
       },
       Check::kMissDistance},
      {"soften_distance_without_soften", kReachable, rigid,
       [](const Case&, Claim& claim) { claim.soften_distance = 0.5; },
       Check::kSoften},
  };
}

void PrintTo(const Fault& fault, std::ostream* out) { *out << fault.name; }

using Param = std::tuple<Fault, Engine>;

class ReachShapingFaultTest : public ::testing::TestWithParam<Param> {
 protected:
  static void SetUpTestSuite() { InitLogging("reach_shaping_checks_test"); }
};

TEST_P(ReachShapingFaultTest, RightPassesFaultFailsForTheRightReason) {
  const auto& [fault, engine] = GetParam();
  const VerifierOptions options = fault_test::OptionsFor(engine);
  const Claim right = fault.right(fault.c);
  const Report before = Verify(options, fault.c, right);
  ASSERT_TRUE(before.passed()) << before.FullReport();
  if (!fault.corrupt) return;
  Claim wrong = right;
  fault.corrupt(fault.c, wrong);
  fault_test::ExpectFailsFor(Verify(options, fault.c, wrong), fault.expected);
}

INSTANTIATE_TEST_SUITE_P(Faults, ReachShapingFaultTest,
                         ::testing::Combine(::testing::ValuesIn(Faults()),
                                            fault_test::BothEngines()),
                         fault_test::FaultAndEngineName());

// The right answer by this file's own rules: the limits rule on top of the
// rigid solver and the edge scan, stretch and soften by hand.
Claim Oracle(const Case& c) {
  if (c.limits) {
    for (bool mirror : {false, true}) {
      if (mirror && AnalyticClaim(Rigid(c)).outcome != Outcome::kReached) break;
      Claim claim = RigidAnswer(c, mirror);
      if (LimitViolationRad(*c.limits, claim.pose.shoulder_angle_rad,
                            claim.pose.elbow_angle_rad) <= kLimitSlackRad) {
        return claim;
      }
    }
    return LimitedByEdgeScan(c);
  }
  if (c.stretch.enabled) {
    const Vec2 o{c.target.x - c.limb.root.x, c.target.y - c.limb.root.y};
    const double d = std::hypot(o.x, o.y);
    const double s = c.limb.upper_length + c.limb.lower_length;
    if (d - s > 1e-9 * s) return StretchedAnswer(c);
    return AnalyticClaim(c);
  }
  if (c.soften > 0) return SoftenedAnswer(c);
  return AnalyticClaim(c);
}

class ReachShapingCatalogueTest : public ::testing::TestWithParam<NamedCase> {};

TEST_P(ReachShapingCatalogueTest, OracleAnswerPasses) {
  for (Engine engine : fault_test::kBothEngines) {
    const Report r = Verify(fault_test::OptionsFor(engine), GetParam().c,
                            Oracle(GetParam().c));
    EXPECT_TRUE(r.passed()) << r.FullReport();
  }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, ReachShapingCatalogueTest,
                         ::testing::ValuesIn(ReachShapingCatalogue()),
                         fault_test::ParamName());

TEST(ReachShapingCatalogueTest, CoversEveryOutcomeOfTheRules) {
  std::vector<Outcome> seen;
  for (const NamedCase& named : ReachShapingCatalogue()) {
    seen.push_back(Verify({}, named.c, Oracle(named.c)).expected_outcome);
  }
  for (Outcome o :
       {Outcome::kReached, Outcome::kReachedSingular, Outcome::kTooFar,
        Outcome::kTooClose, Outcome::kTargetAtRoot, Outcome::kLimited}) {
    EXPECT_NE(std::find(seen.begin(), seen.end(), o), seen.end())
        << OutcomeName(o);
  }
}

TEST(ReachShapingCatalogueTest, RandomCasesPass) {
  for (const NamedCase& named : RandomReachShapingCases(200, 7)) {
    const Report r = Verify({}, named.c, Oracle(named.c));
    EXPECT_TRUE(r.passed()) << named.name << ": " << r.FullReport();
  }
}

TEST(LimitsTest, ExpectedOutcomes) {
  EXPECT_EQ(Verify({}, kBothExcluded, LimitedByEdgeScan(kBothExcluded))
                .expected_outcome,
            Outcome::kLimited);
  EXPECT_EQ(
      Verify({}, kMirrorOnly, RigidAnswer(kMirrorOnly, true)).expected_outcome,
      Outcome::kReached);
}

TEST(LimitsTest, ShoulderPlusPiSatisfiesMinusPi) {
  const JointLimits l{-kPi, -kPi + 0.1, -kPi, kPi};
  EXPECT_EQ(LimitViolationRad(l, kPi, 0.0), 0.0);
  EXPECT_GT(LimitViolationRad(l, kPi - 0.1, 0.0), 0.05);
  EXPECT_LE(LimitViolationRad({0, 1, 0, 1}, 1 + 1e-13, 0.5), kLimitSlackRad);
}

TEST(SoftDistanceTest, Curve) {
  EXPECT_EQ(SoftDistance(0.0, 5.0, 3.0), 5.0);
  EXPECT_EQ(SoftDistance(0.5, 1.0, 3.0), 1.0);  // d <= ds
  // Continuous at ds, below s, increasing.
  EXPECT_NEAR(SoftDistance(0.5, 1.5 + 1e-9, 3.0), 1.5 + 1e-9, 1e-15);
  EXPECT_LT(SoftDistance(0.5, 4.0, 3.0), 3.0);
  EXPECT_NEAR(SoftDistance(0.5, 4.0, 3.0),
              1.5 + 1.5 * (1 - std::exp(-2.5 / 1.5)), 1e-15);
  EXPECT_LT(SoftDistance(0.5, 2.0, 3.0), SoftDistance(0.5, 2.1, 3.0));
  EXPECT_EQ(SoftDistance(1.0, 0.0, 3.0), 0.0);
}

TEST(ValidateTest, ReachShapingNamesTheField) {
  Case c = At({1, 1});
  c.soften = 1.5;
  EXPECT_NE(ValidateCase(c).message().find("soften"), std::string::npos);
  c.soften = std::nan("");
  EXPECT_FALSE(ValidateCase(c).ok());
  c = WithStretch(At({1, 1}), 0.5);
  EXPECT_NE(ValidateCase(c).message().find("stretch.max_ratio"),
            std::string::npos);
  c = WithLimits(At({1, 1}), 1, 0, 0, 1);
  EXPECT_NE(ValidateCase(c).message().find("limits.shoulder_min"),
            std::string::npos);
  c = WithSoften(WithLimits(At({1, 1}), 0, 1, 0, 1), 0.5);
  EXPECT_FALSE(ValidateCase(c).ok());
  const Report r = Verify({}, c, Claim{});
  EXPECT_TRUE(r.Failed(Check::kCaseValid));
}

TEST(CheckNameTest, EveryCheckHasADistinctName) {
  std::vector<std::string> names;
  for (int i = 0; i < kNumChecks; ++i) {
    const std::string name(CheckName(static_cast<Check>(i)));
    EXPECT_NE(name, "unknown");
    for (const std::string& other : names) EXPECT_NE(name, other);
    names.push_back(name);
  }
  EXPECT_EQ(OutcomeName(Outcome::kLimited), "limited");
  EXPECT_EQ(ParseOutcome("LIMITED"), Outcome::kLimited);
}

}  // namespace
}  // namespace ik::verify
