// Joint limits, stretch and soften of a planar case (reach_shaping_checks.h).
#include "verify/reach_shaping_checks.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>

#include "verify/geometry.h"
#include "verify/numerical_ik.h"
#include "verify/rigid_verifier.h"
#include "verify/text.h"

namespace ik::verify {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
using text::Num;

// Rounding allowance for distances of the case, as the rigid checks use.
double MissSlack(const VerifierOptions& options, const Case& c) {
  const Geometry g = MeasureGeometry(c);
  return options.rounding_factor * kEps *
         (std::abs(c.limb.root.x) + std::abs(c.limb.root.y) + g.sum +
          g.distance);
}

double IntervalViolation(double v, double lo, double hi) {
  return std::max({0.0, lo - v, v - hi});
}

bool PoseFinite(const Pose& pose) {
  return std::isfinite(pose.shoulder_angle_rad) &&
         std::isfinite(pose.elbow_angle_rad);
}

// The failures of `from` whose check is one of `keep`, appended to `to`.
void KeepFailures(const Report& from, std::initializer_list<Check> keep,
                  Report& to) {
  for (const Failure& f : from.failures) {
    if (std::find(keep.begin(), keep.end(), f.check) != keep.end()) {
      to.failures.push_back(f);
    }
  }
}

struct Angles {
  double shoulder_rad = 0.0;
  double elbow_rad = 0.0;
};

Angles Mirror(const Geometry& g, Angles a) {
  return {WrapAngle(2.0 * g.target_angle_rad - a.shoulder_rad), -a.elbow_rad};
}

// The unlimited answer's angles for the requested bend, from the rigid
// verdict: the optimum's reached pose (mirrored onto the requested bend), or
// the documented closed form.
Angles UnlimitedAnswer(const Case& c, const Report& rigid) {
  const Geometry& g = rigid.geometry;
  const double sign = c.bend == Bend::kNegative ? -1.0 : 1.0;
  switch (rigid.edge_class) {
    case EdgeClass::kReached: {
      Angles a{rigid.optimum.shoulder_angle_rad, rigid.optimum.elbow_angle_rad};
      if (a.elbow_rad * sign < 0.0) a = Mirror(g, a);
      return a;
    }
    case EdgeClass::kTooFar:
    case EdgeClass::kSingularStretched:
      return {g.target_angle_rad, 0.0};
    case EdgeClass::kTooClose:
    case EdgeClass::kSingularFolded: {
      double shoulder = g.target_angle_rad;
      if (c.limb.upper_length < c.limb.lower_length) shoulder += kPi;
      return {WrapAngle(shoulder), sign * kPi};
    }
    case EdgeClass::kTargetAtRoot: {
      const Vec2 ref = c.reference_direction;
      const double shoulder =
          (ref.x == 0.0 && ref.y == 0.0) ? 0.0 : std::atan2(ref.y, ref.x);
      return {shoulder, sign * kPi};
    }
  }
  return {};
}

enum class Fit { kIn, kOut, kUndecided };

Fit FitOf(const VerifierOptions& options, const JointLimits& limits, Angles a) {
  const double v = LimitViolationRad(limits, a.shoulder_rad, a.elbow_rad);
  const double band = options.limit_decision_band_rad;
  if (v <= kLimitSlackRad - band) return Fit::kIn;
  if (v > kLimitSlackRad + band) return Fit::kOut;
  return Fit::kUndecided;
}

std::string LimitsText(const JointLimits& l) {
  return text::Cat("shoulder [", Num(l.shoulder_min_rad), ", ",
                   Num(l.shoulder_max_rad), "], elbow [", Num(l.elbow_min_rad),
                   ", ", Num(l.elbow_max_rad), "]");
}

std::string AnglesText(Angles a) {
  return text::Cat("(shoulder ", Num(a.shoulder_rad), ", elbow ",
                   Num(a.elbow_rad), ")");
}

// limits: the claimed pose satisfies the limits.
void CheckPoseWithinLimits(const JointLimits& limits, const Pose& pose,
                           Report& report) {
  if (!PoseFinite(pose)) return;
  const double v =
      LimitViolationRad(limits, pose.shoulder_angle_rad, pose.elbow_angle_rad);
  if (v > kLimitSlackRad) {
    Fail(report, Check::kLimits,
         text::Cat("pose ",
                   AnglesText({pose.shoulder_angle_rad, pose.elbow_angle_rad}),
                   " is ", Num(v), " rad outside the limits ",
                   LimitsText(limits), " (allowed ", Num(kLimitSlackRad), ")"));
  }
}

Claim WithoutOtherPose(Claim claim) {
  claim.other_pose.reset();
  claim.reports_other_pose = false;
  return claim;
}

}  // namespace

double LimitViolationRad(const JointLimits& limits, double shoulder_rad,
                         double elbow_rad) {
  const double lo = limits.shoulder_min_rad;
  const double hi = limits.shoulder_max_rad;
  const double shoulder =
      std::min({IntervalViolation(shoulder_rad, lo, hi),
                IntervalViolation(shoulder_rad - 2.0 * kPi, lo, hi),
                IntervalViolation(shoulder_rad + 2.0 * kPi, lo, hi)});
  const double elbow =
      IntervalViolation(elbow_rad, limits.elbow_min_rad, limits.elbow_max_rad);
  return std::max(shoulder, elbow);
}

double SoftDistance(double soften, double distance, double total_length) {
  if (!(soften > 0.0)) return distance;
  const double give = soften * total_length;  // da
  const double start = total_length - give;   // ds
  if (distance <= start) return distance;
  // 1 - exp(-x) without cancellation for small x.
  return start - give * std::expm1(-(distance - start) / give);
}

void CheckReachShapingOff(const Claim& claim, Report& report) {
  if (claim.stretch_factor && !(*claim.stretch_factor == 1.0)) {
    Fail(report, Check::kStretch,
         text::Cat("stretch_factor ", Num(*claim.stretch_factor),
                   " but the limb is not stretched (expected 1)"));
  }
  if (claim.soften_distance && !(*claim.soften_distance == 0.0)) {
    Fail(report, Check::kSoften,
         text::Cat("soften_distance ", Num(*claim.soften_distance),
                   " but soften is off (expected 0)"));
  }
}

Report VerifyWithLimits(const VerifierOptions& options, const Case& rigid,
                        const JointLimits& limits, const Claim& claim) {
  // The unlimited verdict, for its derivation (the claim's pose only seeds
  // the optimiser).
  Claim probe = WithoutOtherPose(claim);
  const Report unlimited = VerifyRigid(options, rigid, probe);
  const Geometry& g = unlimited.geometry;
  const Outcome table_outcome = unlimited.expected_outcome;
  const Angles requested = UnlimitedAnswer(rigid, unlimited);
  const bool reached = table_outcome == Outcome::kReached;
  const Angles mirror = Mirror(g, requested);
  const Fit requested_fit = FitOf(options, limits, requested);
  const Fit mirror_fit = reached ? FitOf(options, limits, mirror) : Fit::kOut;
  const bool limited_allowed =
      requested_fit != Fit::kIn && mirror_fit != Fit::kIn;
  const bool mirror_allowed =
      reached && requested_fit != Fit::kIn && mirror_fit != Fit::kOut;

  Report report;
  const double tol = g.tolerance;
  const double slack = MissSlack(options, rigid);
  if (claim.outcome == Outcome::kLimited) {
    // The claim's own numbers, as the rigid checks judge them.
    KeepFailures(
        unlimited,
        {Check::kCaseValid, Check::kFinite, Check::kAngleRange,
         Check::kForwardKinematics, Check::kMissDistance, Check::kDerivation},
        report);
    report.geometry = unlimited.geometry;
    report.geometric_class = unlimited.geometric_class;
    report.edge_class = unlimited.edge_class;
    report.optimum = unlimited.optimum;
    report.position_error = unlimited.position_error;
    report.relative_position_error = unlimited.relative_position_error;
    report.expected_outcome = limited_allowed             ? Outcome::kLimited
                              : requested_fit == Fit::kIn ? table_outcome
                                                          : Outcome::kReached;
    if (!limited_allowed) {
      Fail(report, Check::kOutcome,
           text::Cat("claimed limited, but the ",
                     requested_fit == Fit::kIn ? "requested" : "mirror",
                     " answer ",
                     AnglesText(requested_fit == Fit::kIn ? requested : mirror),
                     " (", OutcomeName(table_outcome),
                     ") satisfies the limits ", LimitsText(limits)));
    }
    const bool finite = PoseFinite(claim.pose) &&
                        std::isfinite(claim.pose.end.x) &&
                        std::isfinite(claim.pose.end.y);
    report.bounded_optimum = MinimizeInBox(options.minimize, rigid, limits,
                                           finite ? &claim.pose : nullptr);
    const NumericalOptimum& bounded = *report.bounded_optimum;
    if (finite) {
      CheckPoseWithinLimits(limits, claim.pose, report);
      const double true_miss = Distance(claim.pose.end, rigid.target);
      report.miss_gap = true_miss - bounded.miss_distance;
      report.relative_miss_gap = report.miss_gap / g.sum;
      if (!std::isfinite(bounded.miss_distance)) {
        Fail(report, Check::kDerivation,
             "the bounded numerical optimisation failed");
      } else if (report.miss_gap > tol + slack) {
        Fail(report, Check::kOptimality,
             text::Cat("LIMITED pose misses by ", Num(true_miss),
                       " but the best limit-respecting pose found misses by ",
                       Num(bounded.miss_distance), " ",
                       AnglesText({bounded.shoulder_angle_rad,
                                   bounded.elbow_angle_rad}),
                       " (allowed ", Num(tol + slack), " more)"));
      }
    }
    return report;
  }

  // A table outcome: the unlimited answer, or the mirror.
  const double sign = rigid.bend == Bend::kNegative ? -1.0 : 1.0;
  const bool claims_mirror = reached && claim.outcome == Outcome::kReached &&
                             claim.pose.elbow_angle_rad * sign < 0.0;
  Case chosen = rigid;
  if (claims_mirror) {
    chosen.bend =
        rigid.bend == Bend::kNegative ? Bend::kPositive : Bend::kNegative;
  }
  report = claims_mirror ? VerifyRigid(options, chosen, probe) : unlimited;
  report.failures.erase(
      std::remove_if(
          report.failures.begin(), report.failures.end(),
          [](const Failure& f) { return f.check == Check::kOtherPose; }),
      report.failures.end());
  if (claims_mirror && !mirror_allowed) {
    Fail(report, Check::kLimits,
         requested_fit == Fit::kIn
             ? text::Cat("the requested bend's pose ", AnglesText(requested),
                         " satisfies the limits ", LimitsText(limits),
                         ": the mirror pose must not be chosen")
             : text::Cat("the mirror pose ", AnglesText(mirror),
                         " violates the limits ", LimitsText(limits)));
  }
  if (!claims_mirror && requested_fit == Fit::kOut) {
    const bool use_mirror = mirror_fit == Fit::kIn;
    report.expected_outcome =
        use_mirror ? Outcome::kReached : Outcome::kLimited;
    Fail(report, Check::kOutcome,
         text::Cat("claimed ", OutcomeName(claim.outcome), ", but its answer ",
                   AnglesText(requested), " violates the limits ",
                   LimitsText(limits), ": expected ",
                   use_mirror ? "the mirror pose (reached)" : "limited"));
  }
  CheckPoseWithinLimits(limits, claim.pose, report);
  CheckReachShapingOff(claim, report);
  return report;
}

Report VerifyWithStretch(const VerifierOptions& options, const Case& rigid,
                         const StretchSpec& stretch, const Claim& claim) {
  const Geometry g = MeasureGeometry(rigid);
  if (!(g.beyond_reach > g.tolerance)) {
    Report report = VerifyRigid(options, rigid, claim);
    CheckReachShapingOff(claim, report);
    return report;
  }
  const double factor = std::min(g.distance / g.sum, stretch.max_ratio);
  Case scaled = rigid;
  scaled.limb.upper_length *= factor;
  scaled.limb.lower_length *= factor;
  scaled.tolerance = g.tolerance;
  Report report = VerifyRigid(options, scaled, claim);
  report.expected_stretch_factor = factor;
  if (!claim.stretch_factor) {
    Fail(report, Check::kStretch,
         text::Cat("stretched by ", Num(factor),
                   " but the answer carries no stretch_factor"));
  } else if (!(std::abs(*claim.stretch_factor - factor) <=
               4.0 * kEps * factor)) {
    Fail(report, Check::kStretch,
         text::Cat("stretch_factor ", Num(*claim.stretch_factor),
                   ", expected min(d / s, max_ratio) = min(", Num(g.distance),
                   " / ", Num(g.sum), ", ", Num(stretch.max_ratio),
                   ") = ", Num(factor)));
  }
  if (report.Failed(Check::kForwardKinematics)) {
    Fail(report, Check::kStretch,
         text::Cat("the positions are not those of the bones scaled by ",
                   Num(factor), " (upper ", Num(scaled.limb.upper_length),
                   ", lower ", Num(scaled.limb.lower_length), ")"));
  }
  if (claim.soften_distance && !(*claim.soften_distance == 0.0)) {
    Fail(report, Check::kSoften,
         text::Cat("soften_distance ", Num(*claim.soften_distance),
                   " but soften is off (expected 0)"));
  }
  return report;
}

Report VerifyWithSoften(const VerifierOptions& options, const Case& rigid,
                        double soften, const Claim& claim) {
  const Geometry g = MeasureGeometry(rigid);
  const double softened = SoftDistance(soften, g.distance, g.sum);
  Case aimed = rigid;
  if (softened < g.distance) {
    const double ratio = softened / g.distance;
    aimed.target = {rigid.limb.root.x + g.offset.x * ratio,
                    rigid.limb.root.y + g.offset.y * ratio};
  }
  const double expected = g.distance - softened;
  const double slack = MissSlack(options, rigid);
  Claim inner = WithoutOtherPose(claim);
  const bool end_finite =
      std::isfinite(claim.pose.end.x) && std::isfinite(claim.pose.end.y);
  if (end_finite) inner.miss_distance = Distance(claim.pose.end, aimed.target);
  inner.stretch_factor.reset();
  inner.soften_distance.reset();
  Report report = VerifyRigid(options, aimed, inner);
  report.softened_target = aimed.target;
  report.expected_soften_distance = expected;
  // miss_distance is to the real target.
  if (!std::isfinite(claim.miss_distance)) {
    Fail(report, Check::kFinite,
         text::Cat("miss_distance=", Num(claim.miss_distance)));
  } else if (end_finite) {
    const double true_miss = Distance(claim.pose.end, rigid.target);
    if (std::abs(claim.miss_distance - true_miss) > slack ||
        claim.miss_distance < 0.0) {
      Fail(report, Check::kMissDistance,
           text::Cat("miss_distance ", Num(claim.miss_distance),
                     " but |end - target| = ", Num(true_miss),
                     " (allowed difference ", Num(slack), ")"));
    }
  }
  if (!claim.soften_distance) {
    Fail(report, Check::kSoften, "the answer carries no soften_distance");
  } else if (!(std::abs(*claim.soften_distance - expected) <= slack)) {
    Fail(report, Check::kSoften,
         text::Cat("soften_distance ", Num(*claim.soften_distance),
                   ", expected d - softened distance = ", Num(g.distance),
                   " - ", Num(softened), " = ", Num(expected), " (allowed ",
                   Num(slack), ")"));
  }
  if (end_finite && (report.Failed(Check::kOptimality) ||
                     report.Failed(Check::kReachedMiss))) {
    Fail(report, Check::kSoften,
         text::Cat("the end is ", Num(Distance(claim.pose.end, aimed.target)),
                   " from the softened target (", Num(aimed.target.x), ", ",
                   Num(aimed.target.y), "), whose answer misses it by ",
                   Num(report.optimum.miss_distance)));
  }
  if (claim.stretch_factor && !(*claim.stretch_factor == 1.0)) {
    Fail(report, Check::kStretch,
         text::Cat("stretch_factor ", Num(*claim.stretch_factor),
                   " but stretch is off (expected 1)"));
  }
  return report;
}

}  // namespace ik::verify
