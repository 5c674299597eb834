// The analytic solver's answers to the joint-frame catalogue pass
// VerifyJoints, and the same answers judged against a changed case (another
// twist, the pole on the other side, limits dropped, another weight or end
// rotation) fail the check that covers the change: the checks are live on
// real answers, not only on the hand-made ones of joints_verifier_test.
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "verify/geometry.h"
#include "verify/joints_verifier.h"
#include "verify/logging.h"
#include "verify_suite/catalogue.h"
#include "verify_suite/in_process_source.h"

namespace ik::verify {
namespace {

class JointsSolverAnswersTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    InitLogging("joints_verifier_solver_test", false);
  }
};

const NamedJointsCase& Named(const std::string& name) {
  static const std::vector<NamedJointsCase> catalogue = JointsCatalogue();
  for (const NamedJointsCase& n : catalogue) {
    if (n.name == name) return n;
  }
  ADD_FAILURE() << "no catalogue case " << name;
  return catalogue.front();
}

TEST_F(JointsSolverAnswersTest, EveryCatalogueAnswerPasses) {
  std::set<Outcome> outcomes;
  for (const NamedJointsCase& n : JointsCatalogue()) {
    SCOPED_TRACE(n.name);
    const Report r = VerifyJoints({}, n.c, AnalyticClaimJoints(n.c));
    EXPECT_TRUE(r.passed()) << r.FullReport();
    outcomes.insert(r.expected_outcome);
  }
  EXPECT_EQ(outcomes.size(), 6u) << "every outcome of the table, LIMITED too";
}

// The answer to `name`, judged against the case after `change`.
Report JudgedAgainst(const std::string& name,
                     const std::function<void(JointsCase&)>& change) {
  const JointsCase& asked = Named(name).c;
  JointsCase changed = asked;
  change(changed);
  return VerifyJoints({}, changed, AnalyticClaimJoints(asked));
}

TEST_F(JointsSolverAnswersTest, AnotherTwistFailsThePoleSide) {
  for (const char* name :
       {"joints_reached", "joints_twist", "joints_twist_straight",
        "joints_skewed_hinge", "joints_mirrored_parent",
        "joints_non_uniformly_scaled_parent", "joints_pole_on_the_line"}) {
    SCOPED_TRACE(name);
    const Report r =
        JudgedAgainst(name, [](JointsCase& c) { c.twist_angle_rad += 0.3; });
    EXPECT_TRUE(r.Failed(Check::kPolePlane)) << r.FullReport();
  }
}

TEST_F(JointsSolverAnswersTest, ThePoleOnTheOtherSideFailsThePoleSide) {
  for (const char* name : {"joints_reached", "joints_straight_too_far",
                           "joints_sheared_parent", "joints_skewed_hinge"}) {
    SCOPED_TRACE(name);
    const Report r = JudgedAgainst(name, [](JointsCase& c) {
      // The pole mirrored through the root -> target line (model space is
      // fine: a point on the line's other side in any affine frame).
      const Vec3 o = c.root_joint.origin;
      const Vec3 t{c.target.x - o.x, c.target.y - o.y, c.target.z - o.z};
      const Vec3 p{c.pole.x - o.x, c.pole.y - o.y, c.pole.z - o.z};
      const double k = (p.x * t.x + p.y * t.y + p.z * t.z) /
                       (t.x * t.x + t.y * t.y + t.z * t.z);
      c.pole = {o.x + 2 * k * t.x - p.x, o.y + 2 * k * t.y - p.y,
                o.z + 2 * k * t.z - p.z};
    });
    EXPECT_TRUE(r.Failed(Check::kPolePlane)) << r.FullReport();
  }
}

TEST_F(JointsSolverAnswersTest, LimitsDroppedOrAddedFailTheOutcome) {
  Report r = JudgedAgainst("joints_limits_bind_reached",
                           [](JointsCase& c) { c.elbow_limits.reset(); });
  EXPECT_TRUE(r.Failed(Check::kOutcome)) << r.FullReport();
  r = JudgedAgainst("joints_reached", [](JointsCase& c) {
    c.elbow_limits = HingeLimits{0.0, 0.5};
  });
  EXPECT_TRUE(r.Failed(Check::kOutcome)) << r.FullReport();
  EXPECT_TRUE(r.Failed(Check::kLimits)) << r.FullReport();
}

TEST_F(JointsSolverAnswersTest, AnotherWeightFails) {
  Report r = JudgedAgainst("joints_weight_half",
                           [](JointsCase& c) { c.weight = 0.0; });
  EXPECT_TRUE(r.Failed(Check::kWeight)) << r.FullReport();
  r = JudgedAgainst("joints_weight_half",
                    [](JointsCase& c) { c.weight = 1.0; });
  EXPECT_TRUE(r.Failed(Check::kReachedMiss)) << r.FullReport();
  r = JudgedAgainst("joints_weight_one", [](JointsCase& c) { c.weight = 0.5; });
  EXPECT_FALSE(r.passed());
}

TEST_F(JointsSolverAnswersTest, AnotherEndRotationFails) {
  Report r = JudgedAgainst("joints_end_rotation", [](JointsCase& c) {
    c.end_rotation = Quat{0.3, 0.2, 0.1, 0.9};
  });
  EXPECT_TRUE(r.Failed(Check::kEndRotation)) << r.FullReport();
  r = JudgedAgainst("joints_end_rotation_partial_weight",
                    [](JointsCase& c) { c.end_rotation_weight = 1.0; });
  EXPECT_TRUE(r.Failed(Check::kEndRotation)) << r.FullReport();
  r = JudgedAgainst("joints_reached", [](JointsCase& c) {
    c.end_rotation = Quat{0, 0, 0, 1};
  });
  EXPECT_TRUE(r.Failed(Check::kEndRotation)) << r.FullReport();
}

TEST_F(JointsSolverAnswersTest, AnotherHingeAxisOrTargetFails) {
  Report r = JudgedAgainst("joints_skewed_hinge", [](JointsCase& c) {
    c.elbow_axis = {0, 0, 1};
  });
  EXPECT_TRUE(r.Failed(Check::kHingeAxis)) << r.FullReport();
  r = JudgedAgainst("joints_reached",
                    [](JointsCase& c) { c.target.x += 0.01; });
  EXPECT_TRUE(r.Failed(Check::kOptimality)) << r.FullReport();
  r = JudgedAgainst("joints_target_at_root", [](JointsCase& c) {
    c.pole = {c.pole.x + 3, c.pole.y, c.pole.z};
  });
  EXPECT_TRUE(r.Failed(Check::kClosestPose)) << r.FullReport();
}

}  // namespace
}  // namespace ik::verify
