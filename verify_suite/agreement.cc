// Agreement between the answers of different paths.
#include "verify_suite/agreement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "verify/geometry.h"
#include "verify/text.h"

namespace ik::verify {

// Two correct answers near a singular pose can differ in angle by far more
// than rounding: the elbow of a limb 1e-4 rad from stretched can sit 1e-9
// lengths apart in two answers whose ends agree to 1e-16. Hence ends and
// misses are compared, not angles.
std::string Disagreement(const Case& c, const VerifierOptions& options,
                         const PathResult& a, const PathResult& b) {
  const Geometry g = MeasureGeometry(c);
  const double eps = std::numeric_limits<double>::epsilon();
  const double slack =
      options.rounding_factor * eps *
      (std::abs(c.limb.root.x) + std::abs(c.limb.root.y) + g.sum + g.distance);
  const std::string prefix =
      text::Cat(PathName(b.path), " vs ", PathName(a.path), ": ");
  if (a.claim.outcome != b.claim.outcome) {
    return text::Cat(prefix, "outcome ", OutcomeName(b.claim.outcome), " vs ",
                     OutcomeName(a.claim.outcome));
  }
  const Pose& pa = a.claim.pose;
  const Pose& pb = b.claim.pose;
  for (const PathResult* p : {&a, &b}) {
    const Pose& pose = p->claim.pose;
    for (double v : {pose.shoulder_angle_rad, pose.elbow_angle_rad, pose.end.x,
                     pose.end.y, p->claim.miss_distance}) {
      // Such an answer fails the check "finite" on its own.
      if (!std::isfinite(v)) return "";
    }
  }
  if (std::signbit(pa.elbow_angle_rad) != std::signbit(pb.elbow_angle_rad) &&
      pa.elbow_angle_rad != 0.0 && pb.elbow_angle_rad != 0.0) {
    return text::Cat(prefix, "elbow angle ", pb.elbow_angle_rad, " vs ",
                     pa.elbow_angle_rad, " (opposite bends)");
  }
  const double end = Distance(pb.end, pa.end);
  const double miss = std::abs(b.claim.miss_distance - a.claim.miss_distance);
  if (!(end <= slack) || !(miss <= slack)) {
    return text::Cat(prefix, "end (", pb.end.x, ", ", pb.end.y, ") vs (",
                     pa.end.x, ", ", pa.end.y, "): ", end, " apart, misses ",
                     miss, " apart (allowed ", slack, ")");
  }
  return "";
}

namespace {

// Outcome, end, elbow and miss of two claims within `slack`.
std::string SpatialDisagreement(const PathResult& a, const PathResult& b,
                                Outcome outcome_a, Outcome outcome_b,
                                const std::pair<Vec3, Vec3>& ends,
                                const std::pair<Vec3, Vec3>& elbows,
                                const std::pair<double, double>& misses,
                                double slack) {
  const std::string prefix =
      text::Cat(PathName(b.path), " vs ", PathName(a.path), ": ");
  if (outcome_a != outcome_b) {
    return text::Cat(prefix, "outcome ", OutcomeName(outcome_b), " vs ",
                     OutcomeName(outcome_a));
  }
  const auto apart = [](const Vec3& p, const Vec3& q) {
    return std::hypot(p.x - q.x, p.y - q.y, p.z - q.z);
  };
  const double end = apart(ends.first, ends.second);
  const double elbow = apart(elbows.first, elbows.second);
  const double miss = std::abs(misses.first - misses.second);
  // Non-finite answers fail the check "finite" on their own.
  if (!std::isfinite(end + elbow + miss)) return "";
  if (!(end <= slack) || !(elbow <= slack) || !(miss <= slack)) {
    return text::Cat(prefix, "ends ", end, " apart, elbows ", elbow,
                     " apart, misses ", miss, " apart (allowed ", slack, ")");
  }
  return "";
}

}  // namespace

std::string Disagreement3(const Case3& c, const VerifierOptions& options,
                          const PathResult& a, const PathResult& b) {
  const double eps = std::numeric_limits<double>::epsilon();
  const Vec3& root = c.limb.root;
  const double d =
      std::hypot(c.target.x - root.x, c.target.y - root.y, c.target.z - root.z);
  const double scale = std::abs(root.x) + std::abs(root.y) + std::abs(root.z) +
                       c.limb.upper_length + c.limb.lower_length + d;
  // Stretch scales positions by up to max_ratio.
  const double slack =
      options.rounding_factor * eps * scale *
      (c.stretch.enabled ? std::max(1.0, c.stretch.max_ratio) : 1.0);
  return SpatialDisagreement(
      a, b, a.claim_3d.outcome, b.claim_3d.outcome,
      {a.claim_3d.end, b.claim_3d.end}, {a.claim_3d.elbow, b.claim_3d.elbow},
      {a.claim_3d.miss_distance, b.claim_3d.miss_distance}, slack);
}

std::string DisagreementJoints(const JointsCase& c,
                               const VerifierOptions& options,
                               const PathResult& a, const PathResult& b) {
  const double eps = std::numeric_limits<double>::epsilon();
  const auto l1 = [](const Vec3& v) {
    return std::abs(v.x) + std::abs(v.y) + std::abs(v.z);
  };
  const double scale = l1(c.root_joint.origin) + l1(c.elbow_joint.origin) +
                       l1(c.end_joint.origin) + l1(c.target);
  const double slack = options.rounding_factor * eps * scale;
  const JointsClaim& x = a.claim_joints;
  const JointsClaim& y = b.claim_joints;
  return SpatialDisagreement(a, b, x.outcome, y.outcome, {x.end, y.end},
                             {x.elbow, y.elbow},
                             {x.miss_distance, y.miss_distance}, slack);
}

}  // namespace ik::verify
