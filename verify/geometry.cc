// The verifier's own forward kinematics and outcome table.
#include "verify/geometry.h"

#include <cmath>
#include <string>

#include "verify/text.h"

namespace ik::verify {

LimbOffsets ForwardOffsets(double upper_length, double lower_length,
                           double shoulder_angle_rad, double elbow_angle_rad) {
  // Rotating the upper direction by the elbow angle, rather than taking the
  // cosine of the summed angle, gives an evaluation whose rounding differs
  // from the solver's, so agreement is evidence and not a tautology.
  const double cu = std::cos(shoulder_angle_rad);
  const double su = std::sin(shoulder_angle_rad);
  const double ce = std::cos(elbow_angle_rad);
  const double se = std::sin(elbow_angle_rad);
  const double cl = cu * ce - su * se;
  const double sl = su * ce + cu * se;
  LimbOffsets o;
  o.elbow = {upper_length * cu, upper_length * su};
  o.end = {o.elbow.x + lower_length * cl, o.elbow.y + lower_length * sl};
  return o;
}

Pose ForwardKinematics(const Limb& limb, double shoulder_angle_rad,
                       double elbow_angle_rad) {
  const LimbOffsets o = ForwardOffsets(limb.upper_length, limb.lower_length,
                                       shoulder_angle_rad, elbow_angle_rad);
  Pose pose;
  pose.shoulder_angle_rad = shoulder_angle_rad;
  pose.elbow_angle_rad = elbow_angle_rad;
  pose.elbow = Vec2{limb.root.x + o.elbow.x, limb.root.y + o.elbow.y};
  pose.end = {limb.root.x + o.end.x, limb.root.y + o.end.y};
  return pose;
}

double WrapAngle(double angle_rad) {
  const double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  return wrapped <= -kPi ? kPi : wrapped;
}

double AngleBetween(double a_rad, double b_rad) {
  return std::remainder(a_rad - b_rad, 2.0 * kPi);
}

double Norm(Vec2 v) { return std::hypot(v.x, v.y); }

double Distance(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

double DistanceAtBend(double upper_length, double lower_length,
                      double bend_rad) {
  // sqrt(upper) sqrt(lower), not sqrt(upper lower): no overflow near 1e300.
  return std::hypot(upper_length - lower_length, 2.0 * std::sqrt(upper_length) *
                                                     std::sqrt(lower_length) *
                                                     std::cos(0.5 * bend_rad));
}

double EffectiveTolerance(const Case& c) {
  if (c.tolerance > 0.0) return c.tolerance;
  return kDefaultRelativeTolerance *
         (c.limb.upper_length + c.limb.lower_length);
}

Geometry MeasureGeometry(const Case& c) {
  Geometry g;
  g.offset = {c.target.x - c.limb.root.x, c.target.y - c.limb.root.y};
  g.distance = Norm(g.offset);
  g.sum = c.limb.upper_length + c.limb.lower_length;
  g.difference = std::abs(c.limb.upper_length - c.limb.lower_length);
  g.tolerance = EffectiveTolerance(c);
  g.target_angle_rad = WrapAngle(std::atan2(g.offset.y, g.offset.x));
  // Exact (Sterbenz) whenever d is within a factor 2 of s or f.
  g.beyond_reach = g.distance - g.sum;
  g.inside_hole = g.difference - g.distance;
  return g;
}

EdgeClass ClassifyGeometry(const Geometry& g) {
  if (g.distance <= g.tolerance) return EdgeClass::kTargetAtRoot;
  if (g.beyond_reach > g.tolerance) return EdgeClass::kTooFar;
  if (g.inside_hole > g.tolerance) return EdgeClass::kTooClose;
  const double stretch_gap = std::abs(g.beyond_reach);
  const double fold_gap = std::abs(g.inside_hole);
  if (stretch_gap <= g.tolerance || fold_gap <= g.tolerance) {
    return stretch_gap <= fold_gap ? EdgeClass::kSingularStretched
                                   : EdgeClass::kSingularFolded;
  }
  return EdgeClass::kReached;
}

Outcome OutcomeOf(EdgeClass edge_class) {
  switch (edge_class) {
    case EdgeClass::kReached:
      return Outcome::kReached;
    case EdgeClass::kSingularStretched:
    case EdgeClass::kSingularFolded:
      return Outcome::kReachedSingular;
    case EdgeClass::kTooFar:
      return Outcome::kTooFar;
    case EdgeClass::kTooClose:
      return Outcome::kTooClose;
    case EdgeClass::kTargetAtRoot:
      return Outcome::kTargetAtRoot;
  }
  return Outcome::kUnspecified;
}

std::string_view EdgeClassName(EdgeClass edge_class) {
  switch (edge_class) {
    case EdgeClass::kReached:
      return "reached";
    case EdgeClass::kSingularStretched:
      return "singular_stretched";
    case EdgeClass::kSingularFolded:
      return "singular_folded";
    case EdgeClass::kTooFar:
      return "too_far";
    case EdgeClass::kTooClose:
      return "too_close";
    case EdgeClass::kTargetAtRoot:
      return "target_at_root";
  }
  return "unknown";
}

namespace {

bool Bounded(double v) {
  return std::isfinite(v) && std::abs(v) <= kMaxMagnitude;
}

}  // namespace

absl::Status ValidateCase(const Case& c) {
  const auto bad = [](std::string_view field, double value) {
    return absl::InvalidArgumentError(
        text::Cat(field, " = ", value, " is outside the API's domain"));
  };
  const double lengths[] = {c.limb.upper_length, c.limb.lower_length};
  const char* length_names[] = {"upper_length", "lower_length"};
  for (int i = 0; i < 2; ++i) {
    if (!Bounded(lengths[i]) || !(lengths[i] > 0.0)) {
      return bad(length_names[i], lengths[i]);
    }
  }
  const std::pair<const char*, double> values[] = {
      {"root.x", c.limb.root.x},
      {"root.y", c.limb.root.y},
      {"target.x", c.target.x},
      {"target.y", c.target.y},
      {"reference_direction.x", c.reference_direction.x},
      {"reference_direction.y", c.reference_direction.y},
      {"tolerance", c.tolerance}};
  for (const auto& [name, value] : values) {
    if (!Bounded(value)) return bad(name, value);
  }
  if (c.tolerance < 0.0) return bad("tolerance", c.tolerance);
  return ValidateReachShaping(c.limits, c.stretch, c.soften);
}

absl::Status ValidateReachShaping(const std::optional<JointLimits>& limits,
                                  const StretchSpec& stretch, double soften) {
  const auto bad = [](std::string_view field, double value,
                      std::string_view why) {
    return absl::InvalidArgumentError(text::Cat(field, " = ", value, " ", why));
  };
  if (limits) {
    const std::pair<const char*, double> bounds[] = {
        {"limits.shoulder_min", limits->shoulder_min_rad},
        {"limits.shoulder_max", limits->shoulder_max_rad},
        {"limits.elbow_min", limits->elbow_min_rad},
        {"limits.elbow_max", limits->elbow_max_rad}};
    for (const auto& [name, value] : bounds) {
      if (!(std::isfinite(value) && value >= -kPi && value <= kPi)) {
        return bad(name, value, "must be finite and in [-pi, pi]");
      }
    }
    if (!(limits->shoulder_min_rad <= limits->shoulder_max_rad)) {
      return bad("limits.shoulder_min", limits->shoulder_min_rad,
                 "must be <= limits.shoulder_max");
    }
    if (!(limits->elbow_min_rad <= limits->elbow_max_rad)) {
      return bad("limits.elbow_min", limits->elbow_min_rad,
                 "must be <= limits.elbow_max");
    }
  }
  if (stretch.enabled &&
      !(std::isfinite(stretch.max_ratio) && stretch.max_ratio >= 1.0)) {
    return bad("stretch.max_ratio", stretch.max_ratio,
               "must be finite and >= 1");
  }
  if (!(soften >= 0.0 && soften <= 1.0)) {
    return bad("soften", soften, "must be in [0, 1]");
  }
  if (limits && (stretch.enabled || soften != 0.0)) {
    return absl::InvalidArgumentError(
        "limits cannot be combined with stretch or soften");
  }
  if (stretch.enabled && soften != 0.0) {
    return absl::InvalidArgumentError("soften cannot be combined with stretch");
  }
  return absl::OkStatus();
}

}  // namespace ik::verify
