// Elbow limits of a spatial answer, in its bend plane (elbow_limit_checks.h).
#include "verify/elbow_limit_checks.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "verify/geometry.h"
#include "verify/numerical_ik.h"
#include "verify/reach_shaping_checks.h"
#include "verify/text.h"
#include "verify/verifier.h"

namespace ik::verify {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
using text::Num;

// The distance root -> end of the pose the outcome table gives.
double TableReach(const Geometry& g, EdgeClass edge_class) {
  switch (edge_class) {
    case EdgeClass::kReached:
      return g.distance;
    case EdgeClass::kSingularStretched:
    case EdgeClass::kTooFar:
      return g.sum;
    case EdgeClass::kSingularFolded:
    case EdgeClass::kTooClose:
    case EdgeClass::kTargetAtRoot:
      return g.difference;
  }
  return g.distance;
}

bool IsReachedOutcome(Outcome outcome) {
  return outcome == Outcome::kReached || outcome == Outcome::kReachedSingular;
}

std::string LimitsText(const HingeLimits& l) {
  return text::Cat("[", Num(l.min_angle_rad), ", ", Num(l.max_angle_rad), "]");
}

// What the verdict derives from the limits, in the plane.
struct LimitGeometry {
  double lo = 0.0;            // D(max): the shortest allowed reach
  double hi = 0.0;            // D(min): the longest allowed reach
  double posed = 0.0;         // the table pose's reach
  double excess = 0.0;        // posed's distance outside [lo, hi], < 0 inside
  double closest_miss = 0.0;  // max(0, lo - d, d - hi)
  double band = 0.0;          // the decision band, limb units
  double slack = 0.0;         // rounding of positions and distances
};

// limits: LIMITED and moved answers sit at the nearest limit, on the ray.
void CheckAtNearestLimit(const HingeLimits& limits, const LimitGeometry& lg,
                         const Claim& claim, double bend_rad, bool ray_known,
                         Report& report) {
  const bool at_min =
      std::abs(bend_rad - limits.min_angle_rad) <= kLimitSlackRad;
  const bool at_max =
      std::abs(bend_rad - limits.max_angle_rad) <= kLimitSlackRad;
  const bool min_nearest = lg.posed > lg.hi + lg.band;
  const bool max_nearest = lg.posed < lg.lo - lg.band;
  if (min_nearest ? !at_min : max_nearest ? !at_max : !(at_min || at_max)) {
    Fail(report, Check::kLimits,
         text::Cat(OutcomeName(claim.outcome), " with the bend ", Num(bend_rad),
                   min_nearest   ? " not at the nearest limit min_angle "
                   : max_nearest ? " not at the nearest limit max_angle "
                                 : " at neither limit of ",
                   min_nearest   ? Num(limits.min_angle_rad)
                   : max_nearest ? Num(limits.max_angle_rad)
                                 : LimitsText(limits),
                   " (the table pose reaches ", Num(lg.posed),
                   ", the limits allow [", Num(lg.lo), ", ", Num(lg.hi),
                   "]; allowed ", Num(kLimitSlackRad), " rad)"));
  }
  const Vec2 end = claim.pose.end;
  if (ray_known && (std::abs(end.y) > lg.slack || end.x < -lg.slack)) {
    Fail(report, Check::kLimits,
         text::Cat(OutcomeName(claim.outcome), " with the end at (", Num(end.x),
                   ", ", Num(end.y),
                   ") in the bend plane, off the root -> target ray (+x, "
                   "allowed ",
                   Num(lg.slack), ")"));
  }
}

// optimality: no limit-respecting pose is closer than the claim + tol.
void CheckBoundedOptimality(const VerifierOptions& options, const Case& plane,
                            const HingeLimits& limits, const Claim& claim,
                            const LimitGeometry& lg, Report& report) {
  report.bounded_optimum = MinimizeInBox(options.minimize, plane,
                                         BendPlaneLimits(limits), &claim.pose);
  const NumericalOptimum& bounded = *report.bounded_optimum;
  const Geometry& g = report.geometry;
  const double true_miss = Distance(claim.pose.end, plane.target);
  report.miss_gap = true_miss - bounded.miss_distance;
  report.relative_miss_gap = report.miss_gap / g.sum;
  // At the root the end's direction is the pole's, not the target's: up to
  // 2 d worse than the optimum, as the rigid at-root rule.
  const double allowed =
      (g.distance <= g.tolerance ? 2.0 : 1.0) * g.tolerance + lg.slack;
  if (!std::isfinite(bounded.miss_distance)) {
    Fail(report, Check::kDerivation,
         "the bounded numerical optimisation failed");
  } else if (report.miss_gap > allowed) {
    Fail(report, Check::kOptimality,
         text::Cat(
             OutcomeName(claim.outcome), " pose misses by ", Num(true_miss),
             " but the best pose within the elbow limits ", LimitsText(limits),
             " found misses by ", Num(bounded.miss_distance), " (allowed ",
             Num(allowed), " more)"));
  }
}

// The failures of `from` whose check is not one of `drop`.
std::vector<Failure> Without(const std::vector<Failure>& from,
                             std::initializer_list<Check> drop) {
  std::vector<Failure> out;
  for (const Failure& f : from) {
    if (std::find(drop.begin(), drop.end(), f.check) == drop.end()) {
      out.push_back(f);
    }
  }
  return out;
}

}  // namespace

JointLimits BendPlaneLimits(const HingeLimits& limits) {
  return {-kPi, kPi, -limits.max_angle_rad, -limits.min_angle_rad};
}

Report VerifyWithElbowLimits(const VerifierOptions& options, const Case& plane,
                             const HingeLimits& limits, const Claim& claim,
                             double bend_rad, bool ray_known) {
  Report report = Verify(options, plane, claim);  // the unlimited verdict
  if (report.Failed(Check::kCaseValid)) return report;
  const Geometry& g = report.geometry;
  const double upper = plane.limb.upper_length;
  const double lower = plane.limb.lower_length;
  const double tol = g.tolerance;
  LimitGeometry lg;
  lg.lo = DistanceAtBend(upper, lower, limits.max_angle_rad);
  lg.hi = DistanceAtBend(upper, lower, limits.min_angle_rad);
  lg.posed = TableReach(g, report.edge_class);
  lg.excess = std::max(lg.lo - lg.posed, lg.posed - lg.hi);
  lg.closest_miss = std::max({0.0, lg.lo - g.distance, g.distance - lg.hi});
  lg.slack = options.rounding_factor * kEps * (g.sum + g.distance);
  lg.band = lg.slack + std::min(upper, lower) *
                           (kLimitSlackRad + options.limit_decision_band_rad);
  const Outcome table_outcome = report.expected_outcome;
  const bool reached_table = IsReachedOutcome(table_outcome);
  const bool limited_required =
      lg.excess > tol + lg.band ||
      (lg.excess > lg.band && reached_table && lg.closest_miss > tol + lg.band);
  const bool limited_allowed =
      lg.excess > tol - lg.band || (lg.excess > -lg.band && reached_table &&
                                    lg.closest_miss > tol - lg.band);

  // limits: the claimed bend within them.
  if (!(bend_rad >= limits.min_angle_rad - kLimitSlackRad &&
        bend_rad <= limits.max_angle_rad + kLimitSlackRad)) {
    Fail(report, Check::kLimits,
         text::Cat("elbow_angle ", Num(bend_rad), " is outside the limits ",
                   LimitsText(limits), " (allowed ", Num(kLimitSlackRad),
                   " rad)"));
  }
  const bool pose_finite = std::isfinite(claim.pose.end.x) &&
                           std::isfinite(claim.pose.end.y) &&
                           std::isfinite(bend_rad);

  if (claim.outcome == Outcome::kLimited) {
    // The unlimited verdict judges the table's answer, which this is not:
    // only its derivation and the reach-shaping numbers stand.
    report.failures =
        Without(report.failures, {Check::kOutcome, Check::kOptimality,
                                  Check::kReachedMiss, Check::kClosestPose});
    report.expected_outcome =
        limited_allowed ? Outcome::kLimited : table_outcome;
    if (!limited_allowed) {
      Fail(report, Check::kOutcome,
           text::Cat("claimed limited, but the ", OutcomeName(table_outcome),
                     " pose (reach ", Num(lg.posed),
                     ") is within tol = ", Num(tol),
                     " of the reaches the elbow limits ", LimitsText(limits),
                     " allow, [", Num(lg.lo), ", ", Num(lg.hi), "]"));
    }
    if (pose_finite) {
      CheckAtNearestLimit(limits, lg, claim, bend_rad, ray_known, report);
      CheckBoundedOptimality(options, plane, limits, claim, lg, report);
    }
    return report;
  }

  if (limited_required) {
    report.expected_outcome = Outcome::kLimited;
    Fail(report, Check::kOutcome,
         text::Cat("claimed ", OutcomeName(claim.outcome),
                   ", but the elbow limits ", LimitsText(limits),
                   " allow the reaches [", Num(lg.lo), ", ", Num(lg.hi), "], ",
                   Num(lg.excess), " from the ", OutcomeName(table_outcome),
                   " pose's ", Num(lg.posed), " (closest miss ",
                   Num(lg.closest_miss), ", tol ", Num(tol),
                   "): expected limited"));
  }
  // A table pose outside the limits (beyond the band) is moved onto the
  // nearest one; within the band either the table pose (which passes the
  // unlimited verdict's pose rules) or the moved one.
  const bool at_a_limit =
      std::abs(bend_rad - limits.min_angle_rad) <= kLimitSlackRad ||
      std::abs(bend_rad - limits.max_angle_rad) <= kLimitSlackRad;
  const bool table_pose = !report.Failed(Check::kOptimality) &&
                          !report.Failed(Check::kReachedMiss) &&
                          !report.Failed(Check::kClosestPose);
  const bool moved =
      pose_finite && (lg.excess > lg.band ||
                      (lg.excess > -lg.band && at_a_limit && !table_pose));
  if (!moved) return report;
  report.failures =
      Without(report.failures,
              {Check::kOptimality, Check::kReachedMiss, Check::kClosestPose});
  CheckAtNearestLimit(limits, lg, claim, bend_rad, ray_known, report);
  CheckBoundedOptimality(options, plane, limits, claim, lg, report);
  if (IsReachedOutcome(claim.outcome)) {
    const double true_miss = Distance(claim.pose.end, plane.target);
    if (true_miss > tol + lg.slack) {
      Fail(
          report, Check::kReachedMiss,
          text::Cat(OutcomeName(claim.outcome),
                    " at the elbow limit but |end - target| = ", Num(true_miss),
                    " > tol + rounding ", Num(tol + lg.slack)));
    }
  }
  return report;
}

}  // namespace ik::verify
