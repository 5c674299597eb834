// The verifier passes the analytic solver's answers for the whole catalogue
// and for 10,000 random cases, derives outcomes and edge classes as the API
// defines them, never throws and stays quiet (independence_test checks that
// it shares no code with the solver).
#include "verify/verifier.h"

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "verify/geometry.h"
#include "verify/logging.h"
#include "verify/numerical_ik.h"
#include "verify_suite/case_files.h"
#include "verify_suite/catalogue.h"
#include "verify_suite/in_process_source.h"
#include "verify_suite/random_cases.h"

namespace ik::verify {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

class Environment : public ::testing::Environment {
 public:
  void SetUp() override { InitLogging("verifier_test"); }
};
const auto* const kEnvironment =
    ::testing::AddGlobalTestEnvironment(new Environment);

NamedCase FromCatalogue(const std::string& name) {
  for (const NamedCase& c : Catalogue()) {
    if (c.name == name) return c;
  }
  ADD_FAILURE() << "no catalogue case " << name;
  return {};
}

}  // namespace

// Test failures show the case as its JSONL line, not as bytes.
void PrintTo(const NamedCase& named, std::ostream* out) {
  *out << CaseToJson(named).dump();
}

namespace {

std::string CaseName(const ::testing::TestParamInfo<NamedCase>& param_info) {
  return param_info.param.name;
}

class CatalogueTest : public ::testing::TestWithParam<NamedCase> {};

TEST_P(CatalogueTest, AnalyticAnswerPasses) {
  const NamedCase& named = GetParam();
  const Report report = Verify({}, named.c, AnalyticClaim(named.c));
  EXPECT_TRUE(report.passed()) << report.FullReport();
}

TEST_P(CatalogueTest, EnginesAgree) {
  const Case& c = GetParam().c;
  MinimizeOptions ceres;
  ceres.engine = Engine::kCeresSolver;
  const NumericalOptimum tiny = Minimize({}, c, nullptr);
  const NumericalOptimum full = Minimize(ceres, c, nullptr);
  const Geometry g = MeasureGeometry(c);
  // ceres::Solve stops once its projected gradient, x - (x [+] -g), rounds
  // to zero, which at an exactly stretched or folded target (a quartic
  // minimum) leaves ~1e-11 (s + d); TinySolver gets to rounding level.
  EXPECT_NEAR(tiny.miss_distance, full.miss_distance,
              1e-10 * (g.sum + g.distance));
  const Report a = Verify({}, c, AnalyticClaim(c));
  VerifierOptions options;
  options.minimize = ceres;
  const Report b = Verify(options, c, AnalyticClaim(c));
  EXPECT_EQ(a.edge_class, b.edge_class);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, CatalogueTest,
                         ::testing::ValuesIn(Catalogue()), CaseName);

TEST(CatalogueCoverageTest, EveryEdgeClassAndTheToleranceBoundary) {
  std::set<EdgeClass> classes;
  int decided_by_geometry = 0;
  std::set<std::string> names;
  for (const NamedCase& named : Catalogue()) {
    EXPECT_TRUE(names.insert(named.name).second) << named.name;
    EXPECT_TRUE(ValidateCase(named.c).ok()) << named.name;
    const Report r = Verify({}, named.c, AnalyticClaim(named.c));
    classes.insert(r.edge_class);
    decided_by_geometry += r.decided_by_geometry ? 1 : 0;
  }
  EXPECT_EQ(classes.size(), static_cast<std::size_t>(kNumEdgeClasses));
  EXPECT_GE(decided_by_geometry, 4);
}

TEST(RandomCasesTest, TenThousandAnalyticAnswersPass) {
  const std::vector<NamedCase> cases = RandomCases(10'000, 1);
  int failures = 0;
  std::set<EdgeClass> classes;
  for (const NamedCase& named : cases) {
    const Report report = Verify({}, named.c, AnalyticClaim(named.c));
    classes.insert(report.edge_class);
    if (!report.passed() && ++failures <= 10) {
      ADD_FAILURE() << named.name << ": " << report.FullReport() << "\n"
                    << CaseToJson(named).dump();
    }
  }
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(classes.size(), static_cast<std::size_t>(kNumEdgeClasses));
}

// Hand-derived expectations, from the API's table alone.
struct Expected {
  const char* name;
  EdgeClass edge_class;
  bool decided_by_geometry;
};

void PrintTo(const Expected& e, std::ostream* out) { *out << e.name; }

class DerivationTest : public ::testing::TestWithParam<Expected> {};

TEST_P(DerivationTest, EdgeClass) {
  const NamedCase named = FromCatalogue(GetParam().name);
  const Report r = Verify({}, named.c, AnalyticClaim(named.c));
  EXPECT_EQ(EdgeClassName(r.edge_class), EdgeClassName(GetParam().edge_class));
  EXPECT_EQ(r.decided_by_geometry, GetParam().decided_by_geometry);
  EXPECT_EQ(r.geometric_class, r.edge_class);
}

INSTANTIATE_TEST_SUITE_P(
    Catalogue, DerivationTest,
    ::testing::Values(
        Expected{"classic_104_185_225", EdgeClass::kReached, false},
        Expected{"exactly_stretched", EdgeClass::kSingularStretched, false},
        Expected{"exactly_folded", EdgeClass::kSingularFolded, false},
        // d - s is 2.89e-7 plus rounding of s + tol: just over tol.
        Expected{"beyond_by_tolerance", EdgeClass::kTooFar, true},
        Expected{"beyond_by_tolerance_plus_ulp", EdgeClass::kTooFar, true},
        Expected{"inside_by_tolerance_minus_ulp", EdgeClass::kReached, false},
        Expected{"fold_inside_by_tolerance_minus_ulp", EdgeClass::kTooClose,
                 true},
        Expected{"far_beyond_max_magnitude", EdgeClass::kTooFar, false},
        Expected{"too_close", EdgeClass::kTooClose, false},
        Expected{"at_root_on_tolerance", EdgeClass::kTargetAtRoot, false},
        Expected{"at_root_plus_ulp", EdgeClass::kTooClose, false},
        Expected{"equal_bones_just_outside_root", EdgeClass::kReached, false},
        Expected{"tolerance_covers_both_boundaries",
                 EdgeClass::kSingularStretched, false}),
    [](const ::testing::TestParamInfo<Expected>& param_info) {
      return std::string(param_info.param.name);
    });

// The table has no hole: a target beyond reach is never "reached", one in
// the hole never either, at any rounding of s + tol.
TEST(GeometryTest, ExactBoundariesLeaveNoHole) {
  for (const NamedCase& named : RandomCases(20'000, 5)) {
    const Geometry g = MeasureGeometry(named.c);
    if (ClassifyGeometry(g) == EdgeClass::kReached) {
      EXPECT_LE(g.distance, g.sum) << named.name;
      EXPECT_GE(g.distance, g.difference) << named.name;
    }
  }
}

TEST(GeometryTest, ForwardKinematicsOfKnownPoses) {
  const Limb limb{{1, 2}, 3, 4};
  const Pose stretched = ForwardKinematics(limb, 0, 0);
  EXPECT_DOUBLE_EQ(stretched.end.x, 8);
  EXPECT_DOUBLE_EQ(stretched.end.y, 2);
  const Pose right_angle = ForwardKinematics(limb, kPi / 2, -kPi / 2);
  EXPECT_NEAR(right_angle.elbow->x, 1, 1e-15);
  EXPECT_NEAR(right_angle.elbow->y, 5, 1e-15);
  EXPECT_NEAR(right_angle.end.x, 5, 1e-15);
  EXPECT_NEAR(right_angle.end.y, 5, 1e-15);
  EXPECT_EQ(WrapAngle(-kPi), kPi);
  EXPECT_NEAR(AngleBetween(kPi, -kPi), 0, 1e-15);
}

TEST(RobustnessTest, InvalidCasesFailWithoutThrowing) {
  Case c;
  c.target = {1, 1};
  for (double bad : {kNan, kInf, -1.0, 0.0, 1e301}) {
    Case broken = c;
    broken.limb.upper_length = bad;
    const Report r = Verify({}, broken, AnalyticClaim(c));
    EXPECT_TRUE(r.Failed(Check::kCaseValid)) << bad;
  }
  Case bad_target = c;
  bad_target.target.x = kNan;
  EXPECT_TRUE(Verify({}, bad_target, {}).Failed(Check::kCaseValid));
  Case bad_tolerance = c;
  bad_tolerance.tolerance = -1e-9;
  EXPECT_TRUE(Verify({}, bad_tolerance, {}).Failed(Check::kCaseValid));
}

TEST(RobustnessTest, GarbageClaimsFailNamedChecks) {
  const Case c = FromCatalogue("classic_104_185_225").c;
  Claim all_nan;
  all_nan.outcome = Outcome::kReached;
  all_nan.pose = {kNan, kNan, Vec2{kNan, kNan}, {kNan, kNan}};
  all_nan.miss_distance = kNan;
  const Report r = Verify({}, c, all_nan);
  EXPECT_TRUE(r.Failed(Check::kFinite)) << r.FullReport();
  EXPECT_EQ(r.expected_outcome, Outcome::kReached);
  Claim empty;  // OUTCOME_UNSPECIFIED, zero pose
  EXPECT_TRUE(Verify({}, c, empty).Failed(Check::kOutcome));
}

// Ceres writes nothing to stdout or stderr unless asked.
TEST(QuietTest, NoOutputFromEitherEngine) {
  VerifierOptions options;
  options.minimize.engine = Engine::kCeresSolver;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  for (const NamedCase& named : Catalogue()) {
    Verify(options, named.c, AnalyticClaim(named.c));
    Verify({}, named.c, AnalyticClaim(named.c));
  }
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace ik::verify
