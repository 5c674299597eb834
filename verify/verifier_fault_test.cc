// Fault injection: the verifier must FAIL every kind of wrong answer, for the
// right reason (the named check), with both Ceres engines.
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <tuple>

#include "gtest/gtest.h"
#include "verify/fault_test_util.h"
#include "verify/geometry.h"
#include "verify/logging.h"
#include "verify/verifier.h"
#include "verify_suite/in_process_source.h"

namespace ik::verify {
namespace {

using fault_test::Repose;
using fault_test::SetAngles;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const Limb kClassic{{0, 0}, 104, 185};

Case At(Vec2 target, Bend bend = Bend::kPositive, Limb limb = kClassic) {
  Case c;
  c.limb = limb;
  c.target = target;
  c.bend = bend;
  return c;
}

struct Fault {
  const char* name;
  Case c;
  // Turns the analytic (right) answer into a wrong one.
  std::function<void(const Case&, Claim&)> corrupt;
  Check expected;
};

const Case kReachable = At({150, 160});
const Case kTooFar = At({400, 30});
const Case kTooClose = At({30, 40});

std::vector<Fault> Faults() {
  return {
      {"opposite_bend", kReachable,
       [](const Case&, Claim& claim) {
         std::swap(claim.pose, *claim.other_pose);
       },
       Check::kBend},
      {"shoulder_off_by_1e-6_rad", kReachable,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, claim.pose.shoulder_angle_rad + 1e-6,
                claim.pose.elbow_angle_rad);
       },
       Check::kReachedMiss},
      {"elbow_off_by_1e-6_rad", kReachable,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, claim.pose.shoulder_angle_rad,
                claim.pose.elbow_angle_rad - 1e-6);
       },
       Check::kReachedMiss},
      {"angles_off_by_1e-6_rad_positions_kept", kReachable,
       [](const Case&, Claim& claim) {
         claim.pose.shoulder_angle_rad += 1e-6;
         claim.pose.elbow_angle_rad += 1e-6;
       },
       Check::kForwardKinematics},
      {"reached_that_misses", kTooFar,
       [](const Case&, Claim& claim) { claim.outcome = Outcome::kReached; },
       Check::kReachedMiss},
      {"reached_singular_that_misses", kTooFar,
       [](const Case&, Claim& claim) {
         claim.outcome = Outcome::kReachedSingular;
       },
       Check::kReachedMiss},
      {"too_far_bent", kTooFar,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, claim.pose.shoulder_angle_rad, 0.05);
       },
       Check::kClosestPose},
      // Off by 1e-6 rad the miss grows by only ~1e-10 (second order): the
      // optimality check cannot see it, the closed-form shape check must.
      {"too_far_turned_by_1e-6_rad", kTooFar,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, claim.pose.shoulder_angle_rad + 1e-6, 0.0);
       },
       Check::kClosestPose},
      {"too_far_stretched_away", kTooFar,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, WrapAngle(claim.pose.shoulder_angle_rad + kPi), 0.0);
       },
       Check::kOptimality},
      {"too_close_reported_as_reached", kTooClose,
       [](const Case&, Claim& claim) { claim.outcome = Outcome::kReached; },
       Check::kOutcome},
      {"too_close_reported_as_too_far", kTooClose,
       [](const Case&, Claim& claim) { claim.outcome = Outcome::kTooFar; },
       Check::kOutcome},
      {"too_close_folded_the_wrong_way", kTooClose,
       [](const Case& c, Claim& claim) {
         Repose(c, claim, claim.pose.shoulder_angle_rad,
                -claim.pose.elbow_angle_rad);
       },
       Check::kBend},
      {"singular_reported_as_too_far", At({289, 0}),
       [](const Case&, Claim& claim) { claim.outcome = Outcome::kTooFar; },
       Check::kOutcome},
      {"at_root_not_along_reference", At({0, 0}),
       [](const Case& c, Claim& claim) {
         Repose(c, claim, 0.5, claim.pose.elbow_angle_rad);
       },
       Check::kClosestPose},
      {"miss_distance_disagrees_with_pose", kTooFar,
       [](const Case&, Claim& claim) { claim.miss_distance += 1e-3; },
       Check::kMissDistance},
      {"negative_miss_distance", kReachable,
       [](const Case&, Claim& claim) { claim.miss_distance = -1e-300; },
       Check::kMissDistance},
      {"end_disagrees_with_angles", kReachable,
       [](const Case&, Claim& claim) { claim.pose.end.x += 1e-9; },
       Check::kForwardKinematics},
      {"elbow_disagrees_with_angles", kReachable,
       [](const Case&, Claim& claim) { claim.pose.elbow->y -= 1e-9; },
       Check::kForwardKinematics},
      {"nan_shoulder", kReachable,
       [](const Case&, Claim& claim) { claim.pose.shoulder_angle_rad = kNan; },
       Check::kFinite},
      {"nan_miss_distance", kTooFar,
       [](const Case&, Claim& claim) { claim.miss_distance = kNan; },
       Check::kFinite},
      {"infinite_end", kTooClose,
       [](const Case&, Claim& claim) { claim.pose.end.y = -kInf; },
       Check::kFinite},
      {"nan_other_pose", kReachable,
       [](const Case&, Claim& claim) {
         claim.other_pose->elbow_angle_rad = kNan;
       },
       Check::kFinite},
      {"shoulder_out_of_range", kReachable,
       [](const Case& c, Claim& claim) {
         SetAngles(c, claim.pose, claim.pose.shoulder_angle_rad + 2 * kPi,
                   claim.pose.elbow_angle_rad);
       },
       Check::kAngleRange},
      {"shoulder_minus_pi", At({-400, -0.0}),
       [](const Case& c, Claim& claim) { SetAngles(c, claim.pose, -kPi, 0.0); },
       Check::kAngleRange},
      {"missing_other_pose", kReachable,
       [](const Case&, Claim& claim) { claim.other_pose.reset(); },
       Check::kOtherPose},
      {"other_pose_with_the_same_bend", kReachable,
       [](const Case&, Claim& claim) { claim.other_pose = claim.pose; },
       Check::kOtherPose},
      {"other_pose_on_too_far", kTooFar,
       [](const Case&, Claim& claim) { claim.other_pose = claim.pose; },
       Check::kOtherPose},
      {"unspecified_outcome", kReachable,
       [](const Case&, Claim& claim) { claim.outcome = Outcome::kUnspecified; },
       Check::kOutcome},
  };
}

void PrintTo(const Fault& fault, std::ostream* out) { *out << fault.name; }

using Param = std::tuple<Fault, Engine>;

class FaultTest : public ::testing::TestWithParam<Param> {
 protected:
  static void SetUpTestSuite() { InitLogging("verifier_fault_test"); }
};

TEST_P(FaultTest, FailsForTheRightReason) {
  const auto& [fault, engine] = GetParam();
  const VerifierOptions options = fault_test::OptionsFor(engine);
  const Claim right = AnalyticClaim(fault.c);
  // The uncorrupted answer passes, so the failure is the fault's doing.
  const Report before = Verify(options, fault.c, right);
  ASSERT_TRUE(before.passed()) << before.FullReport();
  Claim wrong = right;
  fault.corrupt(fault.c, wrong);
  fault_test::ExpectFailsFor(Verify(options, fault.c, wrong), fault.expected);
}

INSTANTIATE_TEST_SUITE_P(Faults, FaultTest,
                         ::testing::Combine(::testing::ValuesIn(Faults()),
                                            fault_test::BothEngines()),
                         fault_test::FaultAndEngineName());

// A batch answer carries no elbow or other pose: those checks do not apply,
// the others do.
TEST(BatchClaimTest, ChecksWhatABatchCarries) {
  Claim claim = AnalyticClaim(kReachable);
  claim.pose.elbow.reset();
  claim.other_pose.reset();
  claim.reports_other_pose = false;
  EXPECT_TRUE(Verify({}, kReachable, claim).passed());
  claim.pose.end.y += 1e-6;
  EXPECT_TRUE(Verify({}, kReachable, claim).Failed(Check::kForwardKinematics));
}

}  // namespace
}  // namespace ik::verify
