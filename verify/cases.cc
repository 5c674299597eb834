// The catalogue, the random generator and case files.
#include "verify/cases.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>

#include "nlohmann/json.hpp"
#include "verify/geometry.h"
#include "verify/text.h"

namespace ik::verify {
namespace {

using nlohmann::json;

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

// Deterministic on every platform, unlike the std:: distributions.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // [0, 1)
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Below(int n) {
    return static_cast<int>(Next() % static_cast<std::uint64_t>(n));
  }

 private:
  std::uint64_t state_;
};

struct RandomLimb {
  Limb limb;
  double tolerances[2];
};

RandomLimb MakeRandomLimb(SplitMix64& rng, int index) {
  RandomLimb r;
  const double upper = std::pow(10.0, rng.Uniform(-3.0, 3.0));
  // One limb in four has equal bones, one in four very unequal ones.
  double ratio = std::pow(10.0, rng.Uniform(-1.0, 1.0));
  if (index % 4 == 1) ratio = 1.0;
  if (index % 4 == 3)
    ratio = std::pow(10.0, rng.Uniform(2.0, 4.0)) * (rng.Below(2) ? 1.0 : -1.0);
  if (ratio < 0) ratio = -1.0 / ratio;
  r.limb.upper_length = upper;
  r.limb.lower_length = upper * ratio;
  const double s = r.limb.upper_length + r.limb.lower_length;
  if (index % 2 == 0) {
    r.limb.root = {rng.Uniform(-100.0, 100.0) * s,
                   rng.Uniform(-100.0, 100.0) * s};
  }
  r.tolerances[0] = 0.0;
  r.tolerances[1] = std::pow(10.0, rng.Uniform(-12.0, -4.0)) * s;
  return r;
}

// A JSON value for a double that may not be finite (JSON has no NaN).
json Number(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

json PoseToJson(const Pose& pose) {
  json out = {{"shoulder_angle", Number(pose.shoulder_angle_rad)},
              {"elbow_angle", Number(pose.elbow_angle_rad)},
              {"end_x", Number(pose.end.x)},
              {"end_y", Number(pose.end.y)}};
  if (pose.elbow) {
    out["elbow_x"] = Number(pose.elbow->x);
    out["elbow_y"] = Number(pose.elbow->y);
  }
  return out;
}

absl::StatusOr<double> ParseDouble(std::string_view text,
                                   std::string_view field) {
  const std::string s(text::Strip(text));
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) {
    return absl::InvalidArgumentError(
        text::Cat(field, ": not a number: '", s, "'"));
  }
  return v;
}

constexpr const char* kNumberFields[] = {"root_x",    "root_y",   "upper",
                                         "lower",     "target_x", "target_y",
                                         "tolerance", "ref_x",    "ref_y"};

// Builds and validates a case; `number` returns nullopt for an absent field.
absl::StatusOr<NamedCase> Assemble(
    const std::function<absl::StatusOr<std::optional<double>>(const char*)>&
        number,
    std::optional<std::string> name, std::optional<std::string> bend) {
  NamedCase named;
  double values[9];
  const double defaults[9] = {0, 0, NAN, NAN, NAN, NAN, 0, 1, 0};
  for (int i = 0; i < 9; ++i) {
    absl::StatusOr<std::optional<double>> v = number(kNumberFields[i]);
    if (!v.ok()) return v.status();
    if (!v->has_value() && std::isnan(defaults[i])) {
      return absl::InvalidArgumentError(
          text::Cat("missing field ", kNumberFields[i]));
    }
    values[i] = v->value_or(defaults[i]);
  }
  Case& c = named.c;
  c.limb.root = {values[0], values[1]};
  c.limb.upper_length = values[2];
  c.limb.lower_length = values[3];
  c.target = {values[4], values[5]};
  c.tolerance = values[6];
  c.reference_direction = {values[7], values[8]};
  if (bend) {
    const std::optional<Bend> b = ParseBend(*bend);
    if (!b)
      return absl::InvalidArgumentError(text::Cat("bad bend '", *bend, "'"));
    c.bend = *b;
  }
  // Optional features: all four limits or none; stretch_max_ratio enables
  // stretch; soften.
  constexpr const char* kLimitFields[] = {"shoulder_min", "shoulder_max",
                                          "elbow_min", "elbow_max"};
  double limits[4];
  int present = 0;
  for (int i = 0; i < 4; ++i) {
    absl::StatusOr<std::optional<double>> v = number(kLimitFields[i]);
    if (!v.ok()) return v.status();
    if (v->has_value()) {
      limits[i] = **v;
      ++present;
    }
  }
  if (present != 0 && present != 4) {
    return absl::InvalidArgumentError(
        "limits need all of shoulder_min, shoulder_max, elbow_min, elbow_max");
  }
  if (present == 4) {
    c.limits = JointLimits{limits[0], limits[1], limits[2], limits[3]};
  }
  absl::StatusOr<std::optional<double>> ratio = number("stretch_max_ratio");
  if (!ratio.ok()) return ratio.status();
  if (ratio->has_value()) c.stretch = {true, **ratio};
  absl::StatusOr<std::optional<double>> soften = number("soften");
  if (!soften.ok()) return soften.status();
  c.soften = soften->value_or(0.0);
  if (name) named.name = *name;
  if (absl::Status valid = ValidateCase(c); !valid.ok()) return valid;
  return named;
}

absl::StatusOr<std::vector<NamedCase>> ParseJsonl(
    const std::vector<std::pair<int, std::string_view>>& lines) {
  std::vector<NamedCase> cases;
  for (const auto& [number, line] : lines) {
    const json object = json::parse(line, nullptr, /*allow_exceptions=*/false);
    absl::StatusOr<NamedCase> named =
        object.is_discarded() ? absl::InvalidArgumentError("not valid JSON")
                              : CaseFromJson(object);
    if (!named.ok()) {
      return absl::InvalidArgumentError(
          text::Cat("line ", number, ": ", named.status().message()));
    }
    if (named->name.empty()) named->name = text::Cat("line ", number);
    cases.push_back(*std::move(named));
  }
  return cases;
}

absl::StatusOr<std::vector<NamedCase>> ParseCsv(
    const std::vector<std::pair<int, std::string_view>>& lines) {
  std::vector<NamedCase> cases;
  if (lines.empty()) return cases;
  std::vector<std::string> header;
  for (std::string_view h : text::Split(lines[0].second, ',')) {
    header.emplace_back(text::Strip(h));
  }
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto& [number, line] = lines[i];
    std::vector<std::string_view> fields = text::Split(line, ',');
    if (fields.size() != header.size()) {
      return absl::InvalidArgumentError(
          text::Cat("line ", number, ": ", fields.size(),
                    " fields, the header has ", header.size()));
    }
    const auto find = [&](std::string_view key) -> std::optional<std::string> {
      for (std::size_t k = 0; k < header.size(); ++k) {
        if (header[k] == key) {
          return std::string(text::Strip(fields[k]));
        }
      }
      return std::nullopt;
    };
    absl::StatusOr<NamedCase> named = Assemble(
        [&](const char* key) -> absl::StatusOr<std::optional<double>> {
          const std::optional<std::string> text = find(key);
          if (!text || text->empty()) return std::optional<double>();
          absl::StatusOr<double> v = ParseDouble(*text, key);
          if (!v.ok()) return v.status();
          return std::optional<double>(*v);
        },
        find("name"), find("bend"));
    if (!named.ok()) {
      return absl::InvalidArgumentError(
          text::Cat("line ", number, ": ", named.status().message()));
    }
    if (named->name.empty()) named->name = text::Cat("line ", number);
    cases.push_back(*std::move(named));
  }
  return cases;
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

std::vector<NamedCase> FeatureCatalogue() {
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

std::vector<NamedCase> RandomFeatureCases(std::size_t count,
                                          std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<NamedCase> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    Case c;
    const double upper = std::pow(10.0, rng.Uniform(-1.0, 1.0));
    c.limb = {{rng.Uniform(-10, 10), rng.Uniform(-10, 10)},
              upper,
              upper * std::pow(10.0, rng.Uniform(-0.5, 0.5))};
    c.bend = rng.Below(2) ? Bend::kNegative : Bend::kPositive;
    const double s = c.limb.upper_length + c.limb.lower_length;
    const double angle = rng.Uniform(-kPi, kPi);
    const double d = s * rng.Uniform(0.0, 1.6);
    c.target = {c.limb.root.x + d * std::cos(angle),
                c.limb.root.y + d * std::sin(angle)};
    const char* kind = "";
    switch (rng.Below(3)) {
      case 0: {
        kind = "limits";
        const double s0 = rng.Uniform(-kPi, kPi), s1 = rng.Uniform(-kPi, kPi);
        const double e0 = rng.Uniform(-kPi, kPi), e1 = rng.Uniform(-kPi, kPi);
        c.limits = JointLimits{std::min(s0, s1), std::max(s0, s1),
                               std::min(e0, e1), std::max(e0, e1)};
        break;
      }
      case 1:
        kind = "stretch";
        c.stretch = {true, rng.Uniform(1.0, 1.5)};
        break;
      default:
        kind = "soften";
        c.soften = rng.Uniform(0.0, 1.0);
        break;
    }
    out.push_back({text::Cat("random_", kind, "_", i), c});
  }
  return out;
}

std::vector<NamedCase3> RandomCases3(std::size_t count, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<NamedCase3> out;
  out.reserve(count);
  const auto direction = [&rng] {
    // Uniform on the sphere.
    const double z = rng.Uniform(-1.0, 1.0);
    const double a = rng.Uniform(-kPi, kPi);
    const double r = std::sqrt(1.0 - z * z);
    return Vec3{r * std::cos(a), r * std::sin(a), z};
  };
  for (std::size_t i = 0; i < count; ++i) {
    Case3 c;
    const double upper = std::pow(10.0, rng.Uniform(-1.0, 1.0));
    c.limb = {
        {rng.Uniform(-10, 10), rng.Uniform(-10, 10), rng.Uniform(-10, 10)},
        upper,
        upper * std::pow(10.0, rng.Uniform(-0.5, 0.5))};
    const double s = c.limb.upper_length + c.limb.lower_length;
    const Vec3 t = direction();
    const double d = s * rng.Uniform(0.0, 1.6);
    c.target = {c.limb.root.x + d * t.x, c.limb.root.y + d * t.y,
                c.limb.root.z + d * t.z};
    const Vec3 p = direction();
    const double pd = s * rng.Uniform(0.1, 3.0);
    c.pole = {c.limb.root.x + pd * p.x, c.limb.root.y + pd * p.y,
              c.limb.root.z + pd * p.z};
    switch (rng.Below(3)) {
      case 0:
        c.stretch = {true, rng.Uniform(1.0, 1.5)};
        break;
      case 1:
        c.soften = rng.Uniform(0.0, 1.0);
        break;
      default:
        break;
    }
    out.push_back({text::Cat("random3_", i), c});
  }
  return out;
}

std::vector<NamedCase> RandomCases(std::size_t count, std::uint64_t seed) {
  SplitMix64 rng(seed);
  constexpr int kLimbs = 8;
  std::vector<RandomLimb> limbs;
  for (int i = 0; i < kLimbs; ++i) limbs.push_back(MakeRandomLimb(rng, i));
  std::vector<NamedCase> out;
  out.reserve(count);
  for (std::size_t n = 0; n < count; ++n) {
    const RandomLimb& r = limbs[rng.Below(kLimbs)];
    Case c;
    c.limb = r.limb;
    c.bend = rng.Below(2) ? Bend::kNegative : Bend::kPositive;
    c.tolerance = r.tolerances[rng.Below(2)];
    if (rng.Below(5) == 0) {
      const double a = rng.Uniform(-kPi, kPi);
      c.reference_direction = {std::cos(a), std::sin(a)};
    }
    const double s = c.limb.upper_length + c.limb.lower_length;
    const double f = std::abs(c.limb.upper_length - c.limb.lower_length);
    const double tol = EffectiveTolerance(c);
    double d = 0.0;
    const char* kind = "";
    const int bucket = rng.Below(100);
    if (bucket < 30) {
      kind = "inside";
      d = rng.Uniform(f, s);
    } else if (bucket < 45) {
      kind = "beyond";
      d = s * (1.0 + std::pow(10.0, rng.Uniform(-8.0, 3.0)));
    } else if (bucket < 55) {
      kind = "hole";
      d = rng.Uniform(0.0, f);
    } else if (bucket < 70) {
      kind = "outer_boundary";
      d = s + tol * rng.Uniform(-3.0, 3.0);
    } else if (bucket < 85) {
      kind = "inner_boundary";
      d = std::abs(f + tol * rng.Uniform(-3.0, 3.0));
    } else if (bucket < 90) {
      kind = "root";
      d = tol * rng.Uniform(0.0, 3.0);
    } else {
      // Exactly one tolerance from a boundary, or one ulp past that.
      kind = "exact_boundary";
      const double edges[] = {s + tol, s - tol, f + tol, f - tol, tol};
      d = std::abs(edges[rng.Below(5)]);
      const int step = rng.Below(3);
      if (step == 1) d = Up(d);
      if (step == 2) d = Down(d);
    }
    // Exact boundary cases run along an axis, where the realised distance is
    // d itself when the root is at the origin.
    const double angle = std::string_view(kind) == "exact_boundary"
                             ? rng.Below(4) * (kPi / 2)
                             : rng.Uniform(-kPi, kPi);
    const double ca = std::abs(std::cos(angle)) < 1e-15 ? 0.0 : std::cos(angle);
    const double sa = std::abs(std::sin(angle)) < 1e-15 ? 0.0 : std::sin(angle);
    c.target = {c.limb.root.x + d * ca, c.limb.root.y + d * sa};
    out.push_back({text::Cat("random_", seed, "_", n, "_", kind), c});
  }
  return out;
}

absl::StatusOr<std::vector<NamedCase>> ParseCases(std::string_view text,
                                                  CaseFormat format) {
  std::vector<std::pair<int, std::string_view>> lines;
  int number = 0;
  for (std::string_view line : text::Split(text, '\n')) {
    ++number;
    line = text::Strip(line);
    if (line.empty() || line.front() == '#') continue;
    lines.emplace_back(number, line);
  }
  if (format == CaseFormat::kAuto) {
    format = !lines.empty() && lines[0].second.front() == '{'
                 ? CaseFormat::kJsonl
                 : CaseFormat::kCsv;
  }
  return format == CaseFormat::kJsonl ? ParseJsonl(lines) : ParseCsv(lines);
}

absl::StatusOr<std::vector<NamedCase>> LoadCases(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(text::Cat("cannot read ", path));
  std::ostringstream text;
  text << in.rdbuf();
  CaseFormat format = CaseFormat::kAuto;
  if (path.ends_with(".csv")) format = CaseFormat::kCsv;
  if (path.ends_with(".jsonl") || path.ends_with(".json")) {
    format = CaseFormat::kJsonl;
  }
  absl::StatusOr<std::vector<NamedCase>> cases = ParseCases(text.str(), format);
  if (!cases.ok()) {
    return absl::InvalidArgumentError(
        text::Cat(path, ": ", cases.status().message()));
  }
  return cases;
}

json CaseToJson(const NamedCase& named) {
  const Case& c = named.c;
  json out{{"name", named.name},
           {"root_x", c.limb.root.x},
           {"root_y", c.limb.root.y},
           {"upper", c.limb.upper_length},
           {"lower", c.limb.lower_length},
           {"target_x", c.target.x},
           {"target_y", c.target.y},
           {"bend", BendName(c.bend)},
           {"tolerance", c.tolerance},
           {"ref_x", c.reference_direction.x},
           {"ref_y", c.reference_direction.y}};
  if (c.limits) {
    out["shoulder_min"] = c.limits->shoulder_min_rad;
    out["shoulder_max"] = c.limits->shoulder_max_rad;
    out["elbow_min"] = c.limits->elbow_min_rad;
    out["elbow_max"] = c.limits->elbow_max_rad;
  }
  if (c.stretch.enabled) out["stretch_max_ratio"] = c.stretch.max_ratio;
  if (c.soften != 0.0) out["soften"] = c.soften;
  return out;
}

absl::StatusOr<NamedCase> CaseFromJson(const json& object) {
  if (!object.is_object()) {
    return absl::InvalidArgumentError("a case must be a JSON object");
  }
  std::optional<std::string> name, bend;
  if (auto it = object.find("name"); it != object.end()) {
    name = it->is_string() ? it->get<std::string>() : it->dump();
  }
  if (auto it = object.find("bend"); it != object.end()) {
    if (!it->is_string())
      return absl::InvalidArgumentError("bend: not a string");
    bend = it->get<std::string>();
  }
  return Assemble(
      [&](const char* key) -> absl::StatusOr<std::optional<double>> {
        const auto it = object.find(key);
        if (it == object.end() || it->is_null()) return std::optional<double>();
        if (!it->is_number()) {
          return absl::InvalidArgumentError(
              text::Cat(key, ": not a number: ", it->dump()));
        }
        return std::optional<double>(it->get<double>());
      },
      name, bend);
}

json ClaimToJson(const Claim& claim) {
  json out = {{"outcome", OutcomeName(claim.outcome)},
              {"pose", PoseToJson(claim.pose)},
              {"miss_distance", Number(claim.miss_distance)}};
  if (claim.other_pose) out["other_pose"] = PoseToJson(*claim.other_pose);
  return out;
}

}  // namespace ik::verify
