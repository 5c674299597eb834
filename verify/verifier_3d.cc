// Spatial answers, checked in 3D and reduced to the bend plane (verifier_3d.h).
#include "verify/verifier_3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "verify/elbow_limit_checks.h"
#include "verify/geometry.h"
#include "verify/text.h"

namespace ik::verify {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
using text::Num;

Vec3 Sub(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 Scale(Vec3 a, double k) { return {a.x * k, a.y * k, a.z * k}; }
double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double Norm3(Vec3 a) { return std::hypot(a.x, a.y, a.z); }
double L1(Vec3 a) { return std::abs(a.x) + std::abs(a.y) + std::abs(a.z); }
Vec3 Unit(Vec3 a) { return Scale(a, 1.0 / Norm3(a)); }
// The component of `a` perpendicular to the unit vector `axis`.
Vec3 Perpendicular(Vec3 a, Vec3 axis) {
  return Sub(a, Scale(axis, Dot(a, axis)));
}
std::string Text(Vec3 a) {
  return text::Cat("(", Num(a.x), ", ", Num(a.y), ", ", Num(a.z), ")");
}

// Any unit vector perpendicular to the unit vector `axis`, deterministic.
Vec3 AnyPerpendicular(Vec3 axis) {
  const Vec3 helper = std::abs(axis.x) <= std::abs(axis.y) &&
                              std::abs(axis.x) <= std::abs(axis.z)
                          ? Vec3{1, 0, 0}
                      : std::abs(axis.y) <= std::abs(axis.z) ? Vec3{0, 1, 0}
                                                             : Vec3{0, 0, 1};
  return Unit(Cross(axis, helper));
}

bool Bounded(double v) {
  return std::isfinite(v) && std::abs(v) <= kMaxMagnitude;
}

}  // namespace

absl::Status ValidateCase3(const Case3& c) {
  const auto bad = [](std::string_view field, double value) {
    return absl::InvalidArgumentError(
        text::Cat(field, " = ", value, " is outside the API's domain"));
  };
  const std::pair<const char*, double> lengths[] = {
      {"upper_length", c.limb.upper_length},
      {"lower_length", c.limb.lower_length}};
  for (const auto& [name, value] : lengths) {
    if (!Bounded(value) || !(value > 0.0)) return bad(name, value);
  }
  const std::pair<const char*, double> values[] = {
      {"root.x", c.limb.root.x}, {"root.y", c.limb.root.y},
      {"root.z", c.limb.root.z}, {"target.x", c.target.x},
      {"target.y", c.target.y},  {"target.z", c.target.z},
      {"pole.x", c.pole.x},      {"pole.y", c.pole.y},
      {"pole.z", c.pole.z},      {"tolerance", c.tolerance}};
  for (const auto& [name, value] : values) {
    if (!Bounded(value)) return bad(name, value);
  }
  if (c.tolerance < 0.0) return bad("tolerance", c.tolerance);
  if (absl::Status shaping =
          ValidateReachShaping(std::nullopt, c.stretch, c.soften);
      !shaping.ok()) {
    return shaping;
  }
  if (c.elbow_limits) {
    const HingeLimits& l = *c.elbow_limits;
    if (!(l.min_angle_rad >= 0.0 && l.min_angle_rad <= l.max_angle_rad &&
          l.max_angle_rad <= kPi)) {
      return absl::InvalidArgumentError(text::Cat(
          "elbow_limits [", Num(l.min_angle_rad), ", ", Num(l.max_angle_rad),
          "] must satisfy 0 <= min_angle <= max_angle <= pi"));
    }
    if (c.stretch.enabled || c.soften != 0.0) {
      return absl::InvalidArgumentError(
          "elbow_limits cannot be combined with stretch or soften");
    }
  }
  return absl::OkStatus();
}

Report Verify3(const VerifierOptions& options, const Case3& c,
               const Claim3& claim) {
  Report report;
  const auto fail = [&report](Check check, std::string message) {
    report.failures.push_back({check, std::move(message)});
  };
  if (absl::Status valid = ValidateCase3(c); !valid.ok()) {
    fail(Check::kCaseValid, std::string(valid.message()));
    return report;
  }
  {
    std::vector<std::string> bad;
    const auto check = [&](std::string_view name, double v) {
      if (!std::isfinite(v)) bad.push_back(text::Cat(name, "=", Num(v)));
    };
    check("elbow.x", claim.elbow.x);
    check("elbow.y", claim.elbow.y);
    check("elbow.z", claim.elbow.z);
    check("end.x", claim.end.x);
    check("end.y", claim.end.y);
    check("end.z", claim.end.z);
    check("elbow_angle", claim.elbow_angle_rad);
    check("bend_normal.x", claim.bend_normal.x);
    check("bend_normal.y", claim.bend_normal.y);
    check("bend_normal.z", claim.bend_normal.z);
    check("miss_distance", claim.miss_distance);
    if (claim.stretch_factor) check("stretch_factor", *claim.stretch_factor);
    if (claim.soften_distance) check("soften_distance", *claim.soften_distance);
    if (!bad.empty()) {
      fail(Check::kFinite, text::Join(bad, ", "));
      return report;
    }
  }
  const Vec3 root = c.limb.root;
  const double upper = c.limb.upper_length;
  const double lower = c.limb.lower_length;
  const double sum = upper + lower;
  const double tol =
      c.tolerance > 0.0 ? c.tolerance : kDefaultRelativeTolerance * sum;
  const Vec3 target_offset = Sub(c.target, root);
  const Vec3 pole_offset = Sub(c.pole, root);
  const Vec3 elbow_offset = Sub(claim.elbow, root);
  const Vec3 end_offset = Sub(claim.end, root);
  const double distance = Norm3(target_offset);
  const double pole_distance = Norm3(pole_offset);
  const bool at_root = distance <= tol;
  // Rounding of positions, as the planar checks count it.
  const double position_slack =
      options.rounding_factor * kEps * (L1(root) + sum + distance);

  // The bend-plane frame.
  Vec3 e1;
  Vec3 e2;
  bool degenerate = false;
  double frame_conditioning = 1.0;  // how much the pole's rounding tilts e2
  if (!at_root) {
    e1 = Scale(target_offset, 1.0 / distance);
    const Vec3 pole_perp = Perpendicular(pole_offset, e1);
    const double perp = Norm3(pole_perp);
    degenerate = !(perp > kDegeneratePoleRelative * (pole_distance + sum));
    if (!degenerate) {
      e2 = Scale(pole_perp, 1.0 / perp);
      frame_conditioning = 1.0 + pole_distance / perp;
    }
  } else {
    degenerate = !(pole_distance > kDegeneratePoleRelative * sum);
    if (!degenerate) {
      e1 = Scale(pole_offset, 1.0 / pole_distance);
    } else {
      const double elbow_length = Norm3(elbow_offset);
      e1 = elbow_length > 0.0 ? Scale(elbow_offset, 1.0 / elbow_length)
                              : Vec3{1, 0, 0};
    }
  }
  if (at_root || degenerate) {
    // The side comes from the claim: the elbow's offset from the line, else
    // its bend normal, else any perpendicular.
    const Vec3 elbow_perp = Perpendicular(elbow_offset, e1);
    const Vec3 from_normal = Cross(claim.bend_normal, e1);
    if (!at_root && degenerate && Norm3(elbow_perp) > 1e3 * position_slack) {
      e2 = Unit(elbow_perp);
    } else if (Norm3(from_normal) > 0.5) {
      e2 = Unit(Perpendicular(from_normal, e1));
    } else {
      e2 = AnyPerpendicular(e1);
    }
  }
  // Once more perpendicular: the first projection leaves ~eps |pole - root|
  // of e1 in e2 when the pole is near the line, which would tilt the
  // projected positions by far more than rounding.
  e2 = Unit(Perpendicular(e2, e1));
  const Vec3 e3 = Cross(e1, e2);
  const double plane_slack = position_slack * frame_conditioning;

  // The expected bone scale (stretch), for the lengths.
  double factor = 1.0;
  if (c.stretch.enabled && distance - sum > tol) {
    factor = std::min(distance / sum, c.stretch.max_ratio);
  }

  // bone_lengths.
  const double upper_got = Norm3(elbow_offset);
  const double lower_got = Norm3(Sub(claim.end, claim.elbow));
  const double length_slack = position_slack * factor;
  const double upper_error = std::abs(upper_got - upper * factor);
  const double lower_error = std::abs(lower_got - lower * factor);
  report.position_error = std::max(upper_error, lower_error);
  report.relative_position_error =
      report.position_error / (L1(root) + sum * factor);
  if (upper_error > length_slack || lower_error > length_slack) {
    fail(
        Check::kBoneLengths,
        text::Cat("|elbow - root| = ", Num(upper_got),
                  ", |end - elbow| = ", Num(lower_got), "; expected ",
                  Num(upper * factor), " and ", Num(lower * factor),
                  factor != 1.0 ? text::Cat(" (stretched by ", Num(factor), ")")
                                : std::string(),
                  " (allowed ", Num(length_slack), ")"));
  }

  // pole_plane.
  const double elbow_off = Dot(elbow_offset, e3);
  const double end_off = Dot(end_offset, e3);
  if (std::abs(elbow_off) > plane_slack || std::abs(end_off) > plane_slack) {
    fail(Check::kPolePlane,
         text::Cat("elbow is ", Num(elbow_off), " and end ", Num(end_off),
                   " off the plane through root, target and ",
                   degenerate ? "the claim's bend" : "pole", " (normal ",
                   Text(e3), ", allowed ", Num(plane_slack), ")"));
  }
  const double elbow_side = Dot(elbow_offset, e2);
  if (!degenerate && elbow_side < -plane_slack) {
    fail(Check::kPolePlane,
         text::Cat("elbow is on the far side of the pole: ", Num(elbow_side),
                   " along the pole direction ", Text(e2)));
  }

  // elbow_angle.
  const Vec3 lower_bone = Sub(claim.end, claim.elbow);
  const double bend = std::atan2(Norm3(Cross(elbow_offset, lower_bone)),
                                 Dot(elbow_offset, lower_bone));
  const double angle_allowed =
      options.angle_tolerance_rad +
      8.0 * length_slack / (std::min(upper, lower) * factor);
  if (!(claim.elbow_angle_rad >= 0.0 && claim.elbow_angle_rad <= kPi)) {
    fail(Check::kElbowAngle,
         text::Cat("elbow_angle ", Num(claim.elbow_angle_rad),
                   " not in [0, pi]"));
  } else if (std::abs(claim.elbow_angle_rad - bend) > angle_allowed) {
    fail(Check::kElbowAngle,
         text::Cat("elbow_angle ", Num(claim.elbow_angle_rad),
                   " but the bones bend by ", Num(bend), " (allowed ",
                   Num(angle_allowed), ")"));
  }

  // bend_normal.
  const double normal_length = Norm3(claim.bend_normal);
  if (std::abs(normal_length - 1.0) > 1e-12) {
    fail(Check::kBendNormal,
         text::Cat("bend_normal ", Text(claim.bend_normal), " has length ",
                   Num(normal_length), ", not 1"));
  } else {
    const double normal_error = Norm3(Sub(claim.bend_normal, e3));
    const double normal_allowed =
        1e-12 + options.rounding_factor * kEps * frame_conditioning;
    if (normal_error > normal_allowed) {
      fail(Check::kBendNormal,
           text::Cat("bend_normal ", Text(claim.bend_normal),
                     " but u x w = ", Text(e3), " (off by ", Num(normal_error),
                     ", allowed ", Num(normal_allowed), ")"));
    }
  }

  // miss_distance, in 3D.
  const double true_miss = Norm3(Sub(claim.end, c.target));
  const double miss_slack =
      position_slack + options.rounding_factor * kEps * distance;
  if (std::abs(claim.miss_distance - true_miss) > miss_slack ||
      claim.miss_distance < 0.0) {
    fail(Check::kMissDistance,
         text::Cat("miss_distance ", Num(claim.miss_distance),
                   " but |end - target| = ", Num(true_miss),
                   " (allowed difference ", Num(miss_slack), ")"));
  }

  // The planar rules, in the bend plane.
  Case planar;
  planar.limb = {{0.0, 0.0}, upper, lower};
  planar.target = at_root ? Vec2{Dot(target_offset, e1), Dot(target_offset, e2)}
                          : Vec2{distance, 0.0};
  planar.bend = Bend::kNegative;  // the elbow on +y, the pole's side
  planar.tolerance = tol;
  planar.reference_direction = {1.0, 0.0};
  planar.stretch = c.stretch;
  planar.soften = c.soften;
  const Vec2 elbow2{Dot(elbow_offset, e1), Dot(elbow_offset, e2)};
  const Vec2 end2{Dot(end_offset, e1), Dot(end_offset, e2)};
  const Vec2 lower2{end2.x - elbow2.x, end2.y - elbow2.y};
  Claim planar_claim;
  planar_claim.outcome = claim.outcome;
  planar_claim.pose.shoulder_angle_rad = std::atan2(elbow2.y, elbow2.x);
  planar_claim.pose.elbow_angle_rad =
      std::atan2(elbow2.x * lower2.y - elbow2.y * lower2.x,
                 elbow2.x * lower2.x + elbow2.y * lower2.y);
  planar_claim.pose.elbow = elbow2;
  planar_claim.pose.end = end2;
  planar_claim.miss_distance = Distance(end2, planar.target);
  planar_claim.reports_other_pose = false;
  planar_claim.stretch_factor = claim.stretch_factor;
  planar_claim.soften_distance = claim.soften_distance;
  // Rounding grows with the root's magnitude, which the planar case lacks.
  VerifierOptions planar_options = options;
  planar_options.rounding_factor *= (L1(root) + sum + distance) / sum;
  // With elbow limits the end's ray is the case's unless the target and the
  // pole are both at the root (the solver's own direction).
  const Report planar_report =
      c.elbow_limits
          ? VerifyWithElbowLimits(planar_options, planar, *c.elbow_limits,
                                  planar_claim, claim.elbow_angle_rad,
                                  /*ray_known=*/!(at_root && degenerate))
          : Verify(planar_options, planar, planar_claim);
  for (const Failure& f : planar_report.failures) {
    switch (f.check) {
      case Check::kFinite:
      case Check::kAngleRange:
      case Check::kForwardKinematics:
      case Check::kMissDistance:
      case Check::kBend:
      case Check::kOtherPose:
        break;
      default:
        report.failures.push_back(f);
    }
  }
  report.edge_class = planar_report.edge_class;
  report.expected_outcome = planar_report.expected_outcome;
  report.geometric_class = planar_report.geometric_class;
  report.decided_by_geometry = planar_report.decided_by_geometry;
  report.optimum = planar_report.optimum;
  report.bounded_optimum = planar_report.bounded_optimum;
  report.miss_gap = planar_report.miss_gap;
  report.relative_miss_gap = planar_report.relative_miss_gap;
  report.geometry = planar_report.geometry;
  report.expected_stretch_factor = planar_report.expected_stretch_factor;
  report.softened_target = planar_report.softened_target;
  report.expected_soften_distance = planar_report.expected_soften_distance;
  return report;
}

}  // namespace ik::verify
