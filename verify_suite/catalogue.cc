// The named edge cases: planar, reach shaping and 3D.
#include "verify_suite/catalogue.h"

#include <cmath>
#include <limits>

#include "verify/geometry.h"

namespace ik::verify {
namespace {

double Up(double x) {
  return std::nextafter(x, std::numeric_limits<double>::infinity());
}
double Down(double x) {
  return std::nextafter(x, -std::numeric_limits<double>::infinity());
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
  return out;
}

}  // namespace ik::verify
