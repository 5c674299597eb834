// The checks of a rigid planar claim against the verifier's own derivation.
#include "verify/rigid_verifier.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "verify/geometry.h"
#include "verify/numerical_ik.h"
#include "verify/text.h"

namespace ik::verify {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

using text::Num;

double BendSign(Bend bend) { return bend == Bend::kNegative ? -1.0 : 1.0; }

// The closed-form poses the API documents for every outcome but kReached.
enum class PoseKind { kStretched, kFolded, kAtRoot };

// The outcome derived from the numerical optimum (see rigid_verifier.h), or
// nothing when it cannot resolve the tolerance boundary: the true minimum
// miss lies between the triangle-inequality bound max(0, d - s, f - d) and the
// best miss found, so when tol lies within `band` of that interval's low end
// and the optimum has not come within `band` of tol, the optimum cannot say
// on which side of the boundary the target is.
std::optional<EdgeClass> DeriveNumerically(const Geometry& g,
                                           const NumericalOptimum& optimum,
                                           double band) {
  if (g.distance <= g.tolerance) return EdgeClass::kTargetAtRoot;
  const double miss = optimum.miss_distance;
  if (!std::isfinite(miss)) return std::nullopt;
  const double tol = g.tolerance;
  if (std::abs(miss - tol) <= band) return std::nullopt;
  const double bound = std::max({0.0, g.beyond_reach, g.inside_hole});
  if (miss > tol && std::abs(bound - tol) <= band) return std::nullopt;
  const bool folded = std::abs(optimum.elbow_angle_rad) > kPi / 2;
  if (miss > tol) {
    return folded ? EdgeClass::kTooClose : EdgeClass::kTooFar;
  }
  const double stretch_gap = std::abs(g.beyond_reach);
  const double fold_gap = std::abs(g.inside_hole);
  const bool near_stretched = stretch_gap <= tol;
  const bool near_folded = fold_gap <= tol;
  if (!near_stretched && !near_folded) return EdgeClass::kReached;
  if (near_stretched && near_folded) {
    return stretch_gap <= fold_gap ? EdgeClass::kSingularStretched
                                   : EdgeClass::kSingularFolded;
  }
  return folded ? EdgeClass::kSingularFolded : EdgeClass::kSingularStretched;
}

class Checker {
 public:
  Checker(const VerifierOptions& options, const Case& c, Report& report)
      : options_(options), c_(c), report_(report), g_(report.geometry) {
    const double root_size = std::abs(c.limb.root.x) + std::abs(c.limb.root.y);
    position_scale_ = root_size + g_.sum;
    position_slack_ = options.rounding_factor * kEps * position_scale_;
    miss_slack_ =
        options.rounding_factor * kEps * (position_scale_ + g_.distance);
  }

  void Fail(Check check, std::string message) {
    report_.failures.push_back({check, std::move(message)});
  }

  double miss_slack() const { return miss_slack_; }
  double position_scale() const { return position_scale_; }

  // finite: every number of `pose` (named `label` in messages).
  bool Finite(const Pose& pose, std::string_view label) {
    std::vector<std::string> bad;
    const auto check = [&](std::string_view name, double v) {
      if (!std::isfinite(v))
        bad.push_back(text::Cat(label, ".", name, "=", Num(v)));
    };
    check("shoulder_angle", pose.shoulder_angle_rad);
    check("elbow_angle", pose.elbow_angle_rad);
    if (pose.elbow) {
      check("elbow.x", pose.elbow->x);
      check("elbow.y", pose.elbow->y);
    }
    check("end.x", pose.end.x);
    check("end.y", pose.end.y);
    if (bad.empty()) return true;
    Fail(Check::kFinite, text::Join(bad, ", "));
    return false;
  }

  // angle_range and forward_kinematics of a finite pose.
  void RangeAndKinematics(const Pose& pose, std::string_view label) {
    const double shoulder = pose.shoulder_angle_rad;
    const double elbow = pose.elbow_angle_rad;
    if (!(shoulder > -kPi && shoulder <= kPi)) {
      Fail(Check::kAngleRange, text::Cat(label, ".shoulder_angle ",
                                         Num(shoulder), " not in (-pi, pi]"));
    }
    if (!(elbow >= -kPi && elbow <= kPi)) {
      Fail(Check::kAngleRange,
           text::Cat(label, ".elbow_angle ", Num(elbow), " not in [-pi, pi]"));
    }
    const Pose fk = ForwardKinematics(c_.limb, shoulder, elbow);
    double error = Distance(fk.end, pose.end);
    std::string where = "end";
    if (pose.elbow) {
      const double elbow_error = Distance(*fk.elbow, *pose.elbow);
      if (elbow_error > error) {
        error = elbow_error;
        where = "elbow";
      }
    }
    report_.position_error = std::max(report_.position_error, error);
    if (error > position_slack_) {
      Fail(Check::kForwardKinematics,
           text::Cat(label, ".", where, " is ", Num(error),
                     " from the forward kinematics of its angles (allowed ",
                     Num(position_slack_), ")"));
    }
  }

  // closest_pose: the pose is the documented closed form of `kind`.
  void PoseShape(const Pose& pose, PoseKind kind, std::string_view outcome) {
    double shoulder_rad = g_.target_angle_rad;
    double elbow_abs_rad = kPi;
    const char* what = "folded toward the target";
    if (kind == PoseKind::kStretched) {
      elbow_abs_rad = 0.0;
      what = "stretched toward the target";
    } else if (kind == PoseKind::kFolded) {
      // The longer bone points along the ray root->target.
      if (c_.limb.upper_length < c_.limb.lower_length) shoulder_rad += kPi;
    } else {
      const Vec2 ref = c_.reference_direction;
      shoulder_rad =
          (ref.x == 0.0 && ref.y == 0.0) ? 0.0 : std::atan2(ref.y, ref.x);
      what = "folded along the reference direction";
    }
    const double shoulder_error =
        std::abs(AngleBetween(pose.shoulder_angle_rad, shoulder_rad));
    const double elbow_error =
        std::abs(std::abs(pose.elbow_angle_rad) - elbow_abs_rad);
    const double allowed = options_.angle_tolerance_rad;
    if (shoulder_error > allowed || elbow_error > allowed) {
      Fail(Check::kClosestPose,
           text::Cat(
               outcome, " pose must be ", what, " (shoulder ",
               Num(WrapAngle(shoulder_rad)), ", |elbow| ", Num(elbow_abs_rad),
               "); got shoulder ", Num(pose.shoulder_angle_rad), ", elbow ",
               Num(pose.elbow_angle_rad), " (allowed ", Num(allowed), " rad)"));
    }
  }

 private:
  const VerifierOptions& options_;
  const Case& c_;
  Report& report_;
  const Geometry& g_;
  double position_scale_ = 0.0;
  double position_slack_ = 0.0;
  double miss_slack_ = 0.0;
};

}  // namespace

Report VerifyRigid(const VerifierOptions& options, const Case& c,
                   const Claim& claim) {
  Report report;
  if (absl::Status valid = ValidateCase(c); !valid.ok()) {
    report.failures.push_back(
        {Check::kCaseValid, std::string(valid.message())});
    return report;
  }
  report.geometry = MeasureGeometry(c);
  const Geometry& g = report.geometry;
  Checker checker(options, c, report);

  // 1. The claim's own numbers.
  const bool pose_finite = checker.Finite(claim.pose, "pose");
  bool miss_finite = true;
  if (!std::isfinite(claim.miss_distance)) {
    checker.Fail(Check::kFinite,
                 text::Cat("miss_distance=", Num(claim.miss_distance)));
    miss_finite = false;
  }

  // 2. The independent answer.
  report.optimum =
      Minimize(options.minimize, c, pose_finite ? &claim.pose : nullptr);
  const NumericalOptimum& optimum = report.optimum;
  report.geometric_class = ClassifyGeometry(g);
  const double band =
      (options.rounding_factor * kEps + options.boundary_resolution) *
      (g.sum + g.distance);
  const std::optional<EdgeClass> numerical =
      DeriveNumerically(g, optimum, band);
  report.decided_by_geometry = !numerical.has_value();
  report.edge_class = numerical.value_or(report.geometric_class);
  report.expected_outcome = OutcomeOf(report.edge_class);
  if (!std::isfinite(optimum.miss_distance)) {
    checker.Fail(Check::kDerivation, "the numerical optimisation failed");
  } else if (numerical && *numerical != report.geometric_class) {
    checker.Fail(
        Check::kDerivation,
        text::Cat("numerical optimum says ", EdgeClassName(*numerical),
                  " (miss ", Num(optimum.miss_distance), ", elbow ",
                  Num(optimum.elbow_angle_rad), "), the API's table says ",
                  EdgeClassName(report.geometric_class)));
  }

  // 3. The claim against it.
  if (claim.outcome != report.expected_outcome) {
    checker.Fail(Check::kOutcome,
                 text::Cat("claimed ", OutcomeName(claim.outcome),
                           ", expected ", OutcomeName(report.expected_outcome),
                           " (", EdgeClassName(report.edge_class),
                           ": d=", Num(g.distance), " s=", Num(g.sum),
                           " f=", Num(g.difference), " tol=", Num(g.tolerance),
                           ", optimum miss ", Num(optimum.miss_distance), ")"));
  }
  if (pose_finite) {
    const Pose& pose = claim.pose;
    checker.RangeAndKinematics(pose, "pose");
    const double true_miss = Distance(pose.end, c.target);
    if (miss_finite) {
      const double disagreement = std::abs(claim.miss_distance - true_miss);
      if (disagreement > checker.miss_slack() || claim.miss_distance < 0.0) {
        checker.Fail(
            Check::kMissDistance,
            text::Cat("miss_distance ", Num(claim.miss_distance),
                      " but |end - target| = ", Num(true_miss),
                      " (allowed difference ", Num(checker.miss_slack()), ")"));
      }
    }
    if (std::isfinite(optimum.miss_distance)) {
      report.miss_gap = true_miss - optimum.miss_distance;
      report.relative_miss_gap = report.miss_gap / g.sum;
      // The at-root pose is fixed by the reference direction, not by the
      // distance: with d <= tol it can be up to 2 d worse than the optimum.
      const double allowed =
          (claim.outcome == Outcome::kTargetAtRoot ? 2.0 : 1.0) * g.tolerance +
          checker.miss_slack();
      if (report.miss_gap > allowed) {
        checker.Fail(Check::kOptimality,
                     text::Cat("|end - target| = ", Num(true_miss),
                               " but the numerical optimum misses by ",
                               Num(optimum.miss_distance), " (allowed ",
                               Num(allowed), " more)"));
      }
    }
    if (claim.outcome == Outcome::kReached ||
        claim.outcome == Outcome::kReachedSingular) {
      const bool exact =
          claim.outcome == Outcome::kReached && options.strict_reached;
      const double allowed = (exact ? 0.0 : g.tolerance) + checker.miss_slack();
      if (true_miss > allowed) {
        checker.Fail(Check::kReachedMiss,
                     text::Cat(OutcomeName(claim.outcome),
                               " but |end - target| = ", Num(true_miss), " > ",
                               Num(allowed),
                               exact ? " (rounding only)" : " (tolerance)"));
      }
    }
    // The shape each outcome documents.
    const bool singular_folded =
        std::abs(g.inside_hole) < std::abs(g.beyond_reach);
    std::optional<PoseKind> kind;
    switch (claim.outcome) {
      case Outcome::kTooFar:
        kind = PoseKind::kStretched;
        break;
      case Outcome::kTooClose:
        kind = PoseKind::kFolded;
        break;
      case Outcome::kTargetAtRoot:
        kind = PoseKind::kAtRoot;
        break;
      case Outcome::kReachedSingular:
        kind = singular_folded ? PoseKind::kFolded : PoseKind::kStretched;
        break;
      default:
        break;
    }
    if (kind) checker.PoseShape(pose, *kind, OutcomeName(claim.outcome));
    // The bend is the requested one wherever the answer has a sign to choose:
    // the two reached poses, and the +pi/-pi of a folded pose (so a target
    // moving through the too-close zone never flips the limb).
    const bool signed_pose = claim.outcome == Outcome::kReached ||
                             (kind && *kind != PoseKind::kStretched);
    const double sign = BendSign(c.bend);
    if (signed_pose && !(pose.elbow_angle_rad * sign > 0.0)) {
      checker.Fail(Check::kBend, text::Cat("requested ", BendName(c.bend),
                                           " bend, got elbow angle ",
                                           Num(pose.elbow_angle_rad)));
    }
  }
  if (claim.reports_other_pose) {
    const bool reached = claim.outcome == Outcome::kReached;
    if (reached && !claim.other_pose) {
      checker.Fail(Check::kOtherPose, "reached but other_pose is not set");
    } else if (!reached && claim.other_pose) {
      checker.Fail(Check::kOtherPose, text::Cat("other_pose is set for ",
                                                OutcomeName(claim.outcome)));
    } else if (reached && checker.Finite(*claim.other_pose, "other_pose")) {
      const Pose& other = *claim.other_pose;
      checker.RangeAndKinematics(other, "other_pose");
      const double other_miss = Distance(other.end, c.target);
      if (other_miss > checker.miss_slack()) {
        checker.Fail(Check::kOtherPose,
                     text::Cat("other_pose misses by ", Num(other_miss),
                               " (allowed ", Num(checker.miss_slack()), ")"));
      }
      if (!(other.elbow_angle_rad * BendSign(c.bend) < 0.0)) {
        checker.Fail(Check::kOtherPose,
                     text::Cat("other_pose must have the opposite bend to ",
                               BendName(c.bend), ", got elbow angle ",
                               Num(other.elbow_angle_rad)));
      }
    }
  }
  report.relative_position_error =
      report.position_error / checker.position_scale();
  return report;
}

}  // namespace ik::verify
