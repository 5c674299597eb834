// The named edge cases: planar, reach shaping and 3D.
#include "verify_suite/catalogue.h"

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "verify/geometry.h"

namespace ik::verify {
namespace {

double Up(double x) {
  return std::nextafter(x, std::numeric_limits<double>::infinity());
}
double Down(double x) {
  return std::nextafter(x, -std::numeric_limits<double>::infinity());
}

// --- Joint frames, composed as a skeleton does (parent * local) ------------

Vec3 Plus(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 Times(Vec3 a, double k) { return {a.x * k, a.y * k, a.z * k}; }
// The linear part of f applied to v.
Vec3 Linear(const Frame3& f, Vec3 v) {
  return Plus(Plus(Times(f.x_axis, v.x), Times(f.y_axis, v.y)),
              Times(f.z_axis, v.z));
}
Vec3 Point(const Frame3& f, Vec3 p) { return Plus(Linear(f, p), f.origin); }
Frame3 Compose(const Frame3& parent, const Frame3& local) {
  return {Linear(parent, local.x_axis), Linear(parent, local.y_axis),
          Linear(parent, local.z_axis), Point(parent, local.origin)};
}
Frame3 Translation(Vec3 t) { return {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, t}; }
Frame3 Scaling(Vec3 s) { return {{s.x, 0, 0}, {0, s.y, 0}, {0, 0, s.z}, {}}; }
// Right-handed about unit `axis`, by Rodrigues' formula on the basis.
Frame3 Rotation(Vec3 axis, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  const auto turn = [&](Vec3 v) {
    const Vec3 k = axis;
    const Vec3 kxv{k.y * v.z - k.z * v.y, k.z * v.x - k.x * v.z,
                   k.x * v.y - k.y * v.x};
    const double kdv = k.x * v.x + k.y * v.y + k.z * v.z;
    return Plus(Plus(Times(v, c), Times(kxv, s)), Times(k, kdv * (1 - c)));
  };
  return {turn({1, 0, 0}), turn({0, 1, 0}), turn({0, 0, 1}), {}};
}

// An arm under `root`: the elbow `upper` along the root's x, bent by
// `elbow_bend_rad` about its z (scaled by `elbow_scale`), the end `lower`
// along the elbow's own x in the root's units. Target and pole are given
// in root coordinates and stored in model space.
JointsCase Arm(const Frame3& root, Vec3 target, Vec3 pole,
               double elbow_bend_rad = 0.4, double elbow_scale = 1.0) {
  constexpr double kUpper = 3.0, kLower = 2.0;
  JointsCase c;
  c.root_joint = root;
  c.elbow_joint = Compose(
      root, Compose(Translation({kUpper, 0, 0}),
                    Compose(Rotation({0, 0, 1}, -elbow_bend_rad),
                            Scaling({elbow_scale, elbow_scale, elbow_scale}))));
  c.end_joint =
      Compose(c.elbow_joint, Translation({kLower / elbow_scale, 0, 0}));
  c.target = Point(root, target);
  c.pole = Point(root, pole);
  return c;
}

Case Make(Limb limb, Vec2 target, Bend bend = Bend::kPositive,
          double tolerance = 0.0, Vec2 reference = {1.0, 0.0}) {
  Case c;
  c.limb = limb;
  c.target = target;
  c.bend = bend;
  c.tolerance = tolerance;
  c.reference_direction = reference;
  return c;
}

}  // namespace

std::vector<NamedCase> Catalogue() {
  std::vector<NamedCase> out;
  const auto add = [&out](std::string name, Case c) {
    out.push_back({std::move(name), c});
  };
  const Bend kNeg = Bend::kNegative;
  // The classic tutorial limb: upper 104, lower 185 (s = 289, f = 81).
  const Limb classic{{0, 0}, 104, 185};
  // The same bones the other way round, so the upper bone is the longer.
  const Limb reversed{{0, 0}, 185, 104};
  const double tol = 1e-9 * 289.0;
  const double s = 289.0;
  const double f = 81.0;

  add("classic_104_185_225", Make(classic, {225, 0}));
  add("classic_104_185_225_negative", Make(classic, {225, 0}, kNeg));
  add("quadrant_1", Make(classic, {150, 160}));
  add("quadrant_2", Make(classic, {-150, 160}, kNeg));
  add("quadrant_3", Make(classic, {-150, -160}));
  add("quadrant_4", Make(classic, {150, -160}, kNeg));
  add("axis_positive_y", Make(classic, {0, 225}));
  add("axis_negative_x", Make(classic, {-225, 0}, kNeg));
  add("negative_zero_target_y", Make(classic, {-225, -0.0}));
  add("negative_zero_target_x", Make(classic, {-0.0, -225}, kNeg));
  add("negative_zero_root", Make({{-0.0, -0.0}, 104, 185}, {-0.0, 200}));
  add("negative_zero_too_far", Make(classic, {-400, -0.0}));
  add("negative_zero_at_root", Make(classic, {-0.0, -0.0}));

  add("exactly_stretched", Make(classic, {s, 0}));
  add("exactly_stretched_negative_y", Make(classic, {0, -s}, kNeg));
  add("exactly_folded", Make(classic, {f, 0}));
  add("exactly_folded_negative", Make(classic, {0, f}, kNeg));
  add("exactly_folded_upper_longer", Make(reversed, {-f, 0}));

  // The outer boundary, one tolerance and one ulp either side.
  add("beyond_by_tolerance", Make(classic, {s + tol, 0}));
  add("beyond_by_tolerance_plus_ulp", Make(classic, {Up(s + tol), 0}));
  add("inside_by_tolerance", Make(classic, {s - tol, 0}, kNeg));
  add("inside_by_tolerance_minus_ulp", Make(classic, {Down(s - tol), 0}));
  // The inner boundary likewise.
  add("fold_outside_by_tolerance", Make(classic, {0, f + tol}));
  add("fold_outside_by_tolerance_plus_ulp", Make(classic, {0, Up(f + tol)}));
  add("fold_inside_by_tolerance", Make(classic, {0, f - tol}, kNeg));
  add("fold_inside_by_tolerance_minus_ulp",
      Make(classic, {0, Down(f - tol)}, kNeg));
  // The root's tolerance disc.
  add("at_root_on_tolerance", Make(classic, {tol, 0}));
  add("at_root_plus_ulp", Make(classic, {Up(tol), 0}));

  add("far_beyond", Make(classic, {1e6, -1e6}));
  add("far_beyond_negative", Make(classic, {-3e4, 2e4}, kNeg));
  add("far_beyond_max_magnitude", Make(classic, {1e300, -1e300}));
  add("too_close", Make(classic, {30, 40}));
  add("too_close_negative", Make(classic, {-30, 40}, kNeg));
  add("too_close_upper_longer", Make(reversed, {-10, 20}));
  add("too_close_near_root", Make(classic, {3 * tol, 0}));

  const Limb equal{{0, 0}, 1, 1};
  const double equal_tol = 2e-9;
  add("at_root_equal_bones", Make(equal, {0, 0}));
  add("at_root_equal_bones_reference_y", Make(equal, {0, 0}, kNeg, 0, {0, 2}));
  add("at_root_unequal_bones", Make(classic, {0, 0}));
  add("at_root_unequal_bones_reference_negative_x",
      Make(classic, {0, 0}, Bend::kPositive, 0, {-1, -0.0}));
  add("at_root_zero_reference", Make(classic, {0, 0}, kNeg, 0, {0, 0}));
  add("at_root_within_tolerance",
      Make(reversed, {0.5 * tol, -0.5 * tol}, kNeg, 0, {1, -1}));
  add("equal_bones", Make(equal, {1.2, 0.7}));
  add("equal_bones_negative", Make(equal, {-0.3, -1.9}, kNeg));
  add("equal_bones_just_outside_root", Make(equal, {Up(equal_tol), 0}));
  add("equal_bones_near_root", Make(equal, {1e-6, 1e-6}, kNeg));

  // Bones of very different lengths: the annulus is 2e-6 wide.
  const Limb short_upper{{0, 0}, 1e-6, 1};
  const Limb short_lower{{0, 0}, 1, 1e-6};
  add("short_upper_reached", Make(short_upper, {(1 + 5e-7) * std::cos(0.3),
                                                (1 + 5e-7) * std::sin(0.3)}));
  add("short_lower_reached",
      Make(short_lower,
           {(1 - 5e-7) * std::cos(-2.0), (1 - 5e-7) * std::sin(-2.0)}, kNeg));
  add("short_upper_too_close", Make(short_upper, {0.5, 0}));
  add("short_lower_too_far", Make(short_lower, {0, -2}));
  add("short_upper_exactly_stretched", Make(short_upper, {0, 1 + 1e-6}));

  // Tiny and huge limbs, at and far from the origin.
  const Limb tiny{{0, 0}, 1e-9, 2e-9};
  const Limb tiny_far{{1e3, -2e3}, 1e-9, 2e-9};
  const Limb large{{0, 0}, 1e6, 2e6};
  const Limb large_far{{1e9, -1e9}, 1e6, 7e5};
  add("tiny_limb", Make(tiny, {2e-9, 1e-9}));
  add("tiny_limb_too_far", Make(tiny, {-5e-9, 1e-9}, kNeg));
  add("tiny_limb_far_from_origin", Make(tiny_far, {1e3 + 2e-9, -2e3 + 1e-9}));
  add("tiny_limb_far_from_origin_too_close",
      Make(tiny_far, {1e3 + 2e-10, -2e3}, kNeg));
  add("large_limb", Make(large, {2e6, 1e6}));
  add("large_limb_far_from_origin",
      Make(large_far, {1e9 - 1.5e6, -1e9 + 2e5}, kNeg));
  add("large_limb_far_from_origin_too_far",
      Make(large_far, {1e9 + 3e6, -1e9 - 1e6}));
  add("huge_limb", Make({{0, 0}, 1e300, 5e299}, {1e300, 1e300}));
  add("minuscule_limb", Make({{0, 0}, 1e-300, 2e-300}, {2e-300, 1e-300}, kNeg));

  // Explicit tolerances.
  add("tolerance_large_singular",
      Make(classic, {289.4, 0}, Bend::kPositive, 0.5));
  add("tolerance_large_too_far",
      Make(classic, {289.6, 0}, Bend::kPositive, 0.5));
  add("tolerance_large_at_root", Make(classic, {0.3, -0.3}, kNeg, 0.5));
  add("tolerance_covers_both_boundaries",
      Make({{0, 0}, 1, 1e-3}, {1.0008, 0}, Bend::kPositive, 0.01));
  return out;
}

std::vector<NamedCase> ReachShapingCatalogue() {
  std::vector<NamedCase> out;
  const Limb classic{{0, 0}, 104, 185};
  const auto limited = [&out, &classic](std::string name, Vec2 target,
                                        JointLimits limits,
                                        Bend bend = Bend::kPositive) {
    Case c = Make(classic, target, bend);
    c.limits = limits;
    out.push_back({std::move(name), c});
  };
  const auto stretched = [&out, &classic](std::string name, Vec2 target,
                                          double max_ratio,
                                          bool enabled = true) {
    Case c = Make(classic, target);
    c.stretch = {enabled, max_ratio};
    out.push_back({std::move(name), c});
  };
  const auto softened = [&out, &classic](std::string name, Vec2 target,
                                         double soften) {
    Case c = Make(classic, target);
    c.soften = soften;
    out.push_back({std::move(name), c});
  };
  // Reached poses of (150, 160) bend by +-1.49 rad.
  limited("limits_exclude_both_bends", {150, 160}, {-kPi, kPi, -0.3, 0.3});
  limited("limits_allow_only_the_mirror", {150, 160}, {-kPi, kPi, -kPi, 0.0});
  limited("limits_full_range", {150, 160}, {-kPi, kPi, -kPi, kPi});
  // The target of shoulder 0.3, elbow 1.2 (the verifier's own forward
  // kinematics): the solution sits exactly on the limits.
  const Vec2 touch = ForwardKinematics(classic, 0.3, 1.2).end;
  limited("limits_touch_the_solution_elbow", touch, {-kPi, kPi, 0.7, 1.2});
  limited("limits_touch_the_solution_shoulder", touch, {0.3, 1.0, -kPi, kPi});
  limited("limits_target_at_root", {0, 0}, {-kPi, kPi, -1.0, 1.0});
  limited("limits_target_at_root_folded_allowed", {0, 0},
          {-kPi, kPi, -kPi, kPi}, Bend::kNegative);
  limited("limits_too_far_shoulder_excluded", {400, 30}, {0.5, 1.0, -kPi, kPi});
  limited("limits_too_far_within", {400, 30}, {-1.0, 1.0, -0.1, 0.1});
  limited("limits_too_close_fold_excluded", {30, 40}, {-kPi, kPi, -2.0, 2.0});
  limited("limits_single_pose_box", {150, 160}, {0.5, 0.5, 1.0, 1.0});
  limited("limits_shoulder_at_minus_pi", {-300, 0}, {-kPi, -3.0, -0.1, 0.1});
  stretched("stretch_within_ratio", {400, 0}, 1.5);
  // 361.25 = 1.25 * 289 exactly: the factor is exactly max_ratio.
  stretched("stretch_at_exactly_max_ratio", {361.25, 0}, 1.25);
  stretched("stretch_beyond_max_ratio", {500, 100}, 1.2);
  stretched("stretch_not_needed", {150, 160}, 2.0);
  stretched("stretch_ratio_one", {400, 30}, 1.0);
  stretched("stretch_disabled_is_ignored", {400, 30}, 0.5, false);
  softened("soften_near_full_extension", {280, 0}, 0.1);
  softened("soften_at_full_extension", {289, 0}, 0.1);
  softened("soften_one", {150, 160}, 1.0);
  softened("soften_inactive_below_ds", {100, 50}, 0.2);
  softened("soften_too_far", {400, 30}, 0.1);
  softened("soften_one_target_at_root", {0, 0}, 1.0);
  softened("soften_one_into_the_hole", {90, 0}, 1.0);
  return out;
}

std::vector<NamedCase3> Catalogue3() {
  std::vector<NamedCase3> out;
  const auto add = [&out](std::string name, Vec3 root, Vec3 target, Vec3 pole,
                          StretchSpec stretch = {}, double soften = 0.0) {
    Case3 c;
    c.limb = {root, 104, 185};
    c.target = target;
    c.pole = pole;
    c.stretch = stretch;
    c.soften = soften;
    out.push_back({std::move(name), c});
  };
  const Vec3 o{0, 0, 0};
  add("3d_reached", o, {100, 120, 80}, {0, 0, 200});
  add("3d_reached_pole_below", o, {150, 0, 160}, {0, -50, 0});
  add("3d_too_far", o, {300, 100, 50}, {0, 50, 0});
  add("3d_too_close", o, {30, 20, 10}, {0, 0, 10});
  add("3d_exactly_stretched", o, {0, 289, 0}, {1, 0, 0});
  add("3d_exactly_folded", o, {0, 0, 81}, {1, 0, 0});
  add("3d_target_at_root", o, o, {0, 100, 0});
  add("3d_pole_on_the_line", o, {100, 120, 80}, {200, 240, 160});
  add("3d_pole_on_the_line_behind_root", o, {100, 120, 80}, {-50, -60, -40});
  add("3d_pole_at_root", o, {100, 120, 80}, o);
  add("3d_pole_at_target", o, {100, 120, 80}, {100, 120, 80});
  add("3d_target_and_pole_at_root", o, o, o);
  add("3d_pole_just_off_the_line", o, {100, 0, 0}, {50, 1e-3, 0});
  add("3d_far_root", {1e6, -1e6, 5e5}, {1e6 + 100, -1e6 + 120, 5e5 + 80},
      {1e6, -1e6, 5e5 + 200});
  add("3d_stretch_within_ratio", o, {400, 0, 0}, {0, 1, 0}, {true, 1.5});
  add("3d_stretch_at_exactly_max_ratio", o, {0, 0, 361.25}, {1, 0, 0},
      {true, 1.25});
  add("3d_stretch_beyond_max_ratio", o, {0, 500, 100}, {1, 0, 0}, {true, 1.2});
  add("3d_soften_near_full_extension", o, {0, 0, 280}, {5, 5, 0}, {}, 0.1);
  add("3d_soften_one", o, {100, 120, 80}, {0, 0, 200}, {}, 1.0);

  // Elbow limits. The reached target below bends by ~1.95 rad.
  const auto limited = [&out](std::string name, Vec3 target, Vec3 pole,
                              double min_rad, double max_rad,
                              double tolerance = 0.0) {
    Case3 c;
    c.limb = {{1, 2, 3}, 104, 185};
    c.target = {1 + target.x, 2 + target.y, 3 + target.z};
    c.pole = {1 + pole.x, 2 + pole.y, 3 + pole.z};
    c.tolerance = tolerance;
    c.elbow_limits = HingeLimits{min_rad, max_rad};
    out.push_back({std::move(name), c});
  };
  const Vec3 reach{100, 120, 80};
  const Vec3 up{0, 0, 200};
  limited("3d_limits_allow", reach, up, 0.5, 2.5);
  limited("3d_limits_bind_max", reach, up, 0.5, 1.0);
  limited("3d_limits_bind_min", reach, up, 2.5, kPi);
  limited("3d_limits_bind_too_far", {300, 100, 50}, {0, 50, 0}, 0.5, kPi);
  limited("3d_limits_bind_too_close", {30, 20, 10}, {0, 0, 10}, 0.0, 2.0);
  limited("3d_limits_bind_at_root", o, {0, 100, 0}, 0.0, 2.5);
  limited("3d_limits_allow_at_root", o, {0, 100, 0}, 1.0, kPi);
  limited("3d_limits_single_bend", reach, up, 1.0, 1.0);
  // Targets reached exactly at a limit (the law of cosines at 1.2 rad), and
  // one within the tolerance of a limit: REACHED, not LIMITED.
  const double at_bend = std::sqrt(104.0 * 104.0 + 185.0 * 185.0 +
                                   2.0 * 104.0 * 185.0 * std::cos(1.2));
  limited("3d_limits_reached_exactly_at_min", {at_bend, 0, 0}, up, 1.2, 2.0);
  limited("3d_limits_reached_exactly_at_max", {at_bend, 0, 0}, up, 0.3, 1.2);
  limited("3d_limits_reached_within_tolerance", {at_bend + 0.5, 0, 0}, up, 1.2,
          2.0, 1.0);
  return out;
}

std::vector<NamedJointsCase> JointsCatalogue() {
  std::vector<NamedJointsCase> out;
  const auto add = [&out](std::string name, JointsCase c) {
    out.push_back({std::move(name), c});
  };
  // Bones 3 and 2 (d_max 5, d_min 1 for the perpendicular hinge +z).
  const Frame3 root = Translation({1, 2, 3});
  const Vec3 up{0, 0, 5};
  const Vec3 reach{2, 3, 1};
  add("joints_reached", Arm(root, reach, up));
  add("joints_straight_too_far", Arm(root, {10, 2, -1}, {0, 5, 0}, 0.0));
  add("joints_folded_too_close", Arm(root, {0.3, 0.2, 0.1}, {0, 0, 4}, kPi));
  add("joints_exactly_stretched", Arm(root, {0, 5, 0}, {1, 0, 0}));
  add("joints_exactly_folded", Arm(root, {0, 0, 1}, {1, 0, 0}));
  add("joints_target_at_root", Arm(root, {0, 0, 0}, {0, 4, 0}));
  add("joints_target_and_pole_at_root", Arm(root, {0, 0, 0}, {0, 0, 0}));
  add("joints_pole_on_the_line", Arm(root, reach, {4, 6, 2}));
  add("joints_pole_behind_the_root", Arm(root, reach, {-2, -3, -1}));
  add("joints_pole_at_root", Arm(root, reach, {0, 0, 0}));
  add("joints_pole_on_the_line_straight", Arm(root, reach, {4, 6, 2}, 0.0));
  {
    JointsCase c = Arm(root, {2.5, 2, 1}, up);
    c.elbow_axis = {0.3, 0.2, 1};
    add("joints_skewed_hinge", c);
    c.target = Point(root, {20, 0, 0});
    add("joints_skewed_hinge_too_far", c);
    c.target = Point(root, {0.2, 0.1, 0});
    add("joints_skewed_hinge_too_close", c);
  }
  const Frame3 mirrored = Compose(Translation({-4, 1, 2}), Scaling({-1, 1, 1}));
  add("joints_mirrored_parent", Arm(mirrored, reach, up));
  const Frame3 scaled =
      Compose(Translation({0.5, -1, 2}),
              Compose(Scaling({2, 0.5, 1.5}), Rotation({0.6, 0, 0.8}, 0.7)));
  add("joints_non_uniformly_scaled_parent", Arm(scaled, reach, up));
  const Frame3 sheared{{1, 0, 0}, {0.4, 1, 0}, {0, 0.3, 1}, {2, 0, -1}};
  add("joints_sheared_parent", Arm(sheared, reach, up));
  add("joints_scaled_elbow_frame", Arm(root, reach, up, 0.4, 2.5));
  add("joints_far_root", Arm(Translation({1e4, -2e4, 5e3}), reach, up));
  for (const auto& [name, weight] :
       {std::pair<const char*, double>{"joints_weight_zero", 0.0},
        {"joints_weight_half", 0.5},
        {"joints_weight_one", 1.0}}) {
    JointsCase c = Arm(root, reach, up);
    c.weight = weight;
    add(name, c);
  }
  {
    JointsCase c = Arm(root, reach, up);
    c.twist_angle_rad = 0.8;
    add("joints_twist", c);
    c = Arm(root, {10, 2, -1}, {0, 5, 0}, 0.0);
    c.twist_angle_rad = -1.2;
    add("joints_twist_straight", c);
  }
  const auto limited = [&](std::string name, Vec3 target, double min_rad,
                           double max_rad) {
    JointsCase c = Arm(root, target, up);
    c.elbow_limits = HingeLimits{min_rad, max_rad};
    add(std::move(name), c);
  };
  limited("joints_limits_bind_reached", reach, 0.0, 0.5);
  limited("joints_limits_bind_too_close", {0.3, 0.2, 0.1}, 0.0, 2.0);
  limited("joints_limits_bind_too_far", {10, 2, -1}, 0.3, kPi);
  limited("joints_limits_allow", reach, 0.0, kPi);
  // The target at the distance of bend 1 rad: reached exactly at the limit.
  limited("joints_limits_touch", {std::sqrt(13.0 + 12.0 * std::cos(1.0)), 0, 0},
          0.0, 1.0);
  {
    JointsCase c = Arm(root, reach, up);
    c.end_rotation = Quat{0.2, 0.3, 0.1, 0.9};
    add("joints_end_rotation", c);
    c.weight = 0.7;
    c.end_rotation_weight = 0.4;
    add("joints_end_rotation_partial_weight", c);
    c = Arm(mirrored, reach, up);
    c.end_rotation = Quat{0, 0, 1, 0};
    add("joints_end_rotation_mirrored_parent", c);
  }
  {
    JointsCase c = Arm(root, {4.8, 0, 0}, up);
    c.soften = 0.2;
    add("joints_soften_near_full_extension", c);
    c.target = Point(root, {9, 1, 0});
    add("joints_soften_too_far", c);
  }
  return out;
}

}  // namespace ik::verify
