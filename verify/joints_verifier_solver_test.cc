// The analytic solver's answers to the joint-frame catalogue pass
// VerifyJoints, and the same answers judged against a changed case (another
// twist, the pole on the other side, limits dropped, another weight or end
// rotation) fail the check that covers the change: the checks are live on
// real answers, not only on the hand-made ones of joints_verifier_test.
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "verify/geometry.h"
#include "verify/joints_verifier.h"
#include "verify/logging.h"
#include "verify/text.h"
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

// Seeded random chains: rotated, scaled, sheared and mirrored parents, a
// uniformly scaled elbow frame, bent input poses, skewed hinges, targets
// inside, beyond and within the hole, poles anywhere, twist, weight, limits
// and end rotations. Every answer of the solver must pass.
TEST_F(JointsSolverAnswersTest, RandomChainsPass) {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto vec = [&](double scale) {
    return Vec3{scale * unit(rng), scale * unit(rng), scale * unit(rng)};
  };
  int checked = 0;
  std::vector<std::string> failures;
  for (int i = 0; i < 400; ++i) {
    JointsCase c;
    // A parent: any invertible affine map, mirrored half the time.
    Frame3 root{vec(1.5), vec(1.5), vec(1.5), vec(10)};
    if (i % 2 == 0)
      root.x_axis = {-root.x_axis.x, -root.x_axis.y, -root.x_axis.z};
    c.root_joint = root;
    // The elbow: a rotation of the root (by the root's own axes) at a
    // random offset, times a uniform scale.
    const Vec3 axis = vec(1);
    const double n = std::hypot(axis.x, axis.y, axis.z);
    const double angle = 3.0 * unit(rng), s = std::sin(angle),
                 co = std::cos(angle), k = 0.5 + 0.5 * (unit(rng) + 1.0);
    const auto turn = [&](Vec3 v) {
      const Vec3 a{axis.x / n, axis.y / n, axis.z / n};
      const Vec3 axv{a.y * v.z - a.z * v.y, a.z * v.x - a.x * v.z,
                     a.x * v.y - a.y * v.x};
      const double adv = a.x * v.x + a.y * v.y + a.z * v.z;
      return Vec3{k * (v.x * co + axv.x * s + a.x * adv * (1 - co)),
                  k * (v.y * co + axv.y * s + a.y * adv * (1 - co)),
                  k * (v.z * co + axv.z * s + a.z * adv * (1 - co))};
    };
    const auto linear = [](const Frame3& f, Vec3 v) {
      return Vec3{f.x_axis.x * v.x + f.y_axis.x * v.y + f.z_axis.x * v.z,
                  f.x_axis.y * v.x + f.y_axis.y * v.y + f.z_axis.y * v.z,
                  f.x_axis.z * v.x + f.y_axis.z * v.y + f.z_axis.z * v.z};
    };
    const auto point = [&](const Frame3& f, Vec3 v) {
      const Vec3 l = linear(f, v);
      return Vec3{l.x + f.origin.x, l.y + f.origin.y, l.z + f.origin.z};
    };
    Frame3 elbow_local{turn({1, 0, 0}), turn({0, 1, 0}), turn({0, 0, 1}),
                       vec(3)};
    c.elbow_joint = {
        linear(root, elbow_local.x_axis), linear(root, elbow_local.y_axis),
        linear(root, elbow_local.z_axis), point(root, elbow_local.origin)};
    c.end_joint = c.elbow_joint;
    c.end_joint.origin = point(c.elbow_joint, vec(2));
    c.elbow_axis = i % 3 == 0 ? Vec3{0, 0, 1} : vec(1);
    const JointsChainLengths lengths = MeasureJointsChain(c);
    const double reach =
        (lengths.upper + lengths.lower) * (0.1 + 1.2 * (unit(rng) + 1.0) / 2.0);
    Vec3 direction = vec(1);
    const double dn = std::hypot(direction.x, direction.y, direction.z);
    direction = {direction.x / dn * reach, direction.y / dn * reach,
                 direction.z / dn * reach};
    c.target = point(root, direction);
    c.pole = point(root, vec(5));
    c.twist_angle_rad = i % 4 == 0 ? unit(rng) : 0.0;
    c.weight = i % 5 == 0 ? 0.3 + 0.6 * (unit(rng) + 1.0) / 2.0 : 1.0;
    if (i % 7 == 0) {
      const double a = 1.5 * (unit(rng) + 1.0), b = 1.5 * (unit(rng) + 1.0);
      c.elbow_limits = HingeLimits{std::min(a, b), std::max(a, b)};
    } else if (i % 11 == 0) {
      c.soften = 0.3 * (unit(rng) + 1.0) / 2.0;
    }
    if (i % 6 == 0) {
      // A rotation end frame: the elbow's own (a similarity).
      const Vec3 q = vec(1);
      c.end_rotation = Quat{q.x, q.y, q.z, unit(rng)};
      c.end_rotation_weight = (unit(rng) + 1.0) / 2.0;
    }
    if (!ValidateJointsCase(c).ok()) continue;
    ++checked;
    const Report r = VerifyJoints({}, c, AnalyticClaimJoints(c));
    if (!r.passed()) {
      failures.push_back(text::Cat("case ", i, ": ", r.FullReport()));
    }
  }
  EXPECT_GE(checked, 300);
  EXPECT_TRUE(failures.empty())
      << failures.size() << " failures; first: " << failures[0];
}

}  // namespace
}  // namespace ik::verify
