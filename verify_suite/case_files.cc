// Case files (CSV, JSONL) and the JSON forms of cases and claims.
#include "verify_suite/case_files.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include "nlohmann/json.hpp"
#include "verify/geometry.h"
#include "verify/text.h"

namespace ik::verify {

using nlohmann::json;

namespace {

json QuatToJson(const Quat& q) {
  return {{"x", JsonNumber(q.x)},
          {"y", JsonNumber(q.y)},
          {"z", JsonNumber(q.z)},
          {"w", JsonNumber(q.w)}};
}

json HingeLimitsToJson(const HingeLimits& l) {
  return {{"min_angle", JsonNumber(l.min_angle_rad)},
          {"max_angle", JsonNumber(l.max_angle_rad)}};
}

json FrameToJson(const Frame3& f) {
  return {{"x_axis", Vec3ToJson(f.x_axis)},
          {"y_axis", Vec3ToJson(f.y_axis)},
          {"z_axis", Vec3ToJson(f.z_axis)},
          {"origin", Vec3ToJson(f.origin)}};
}

json PoseToJson(const Pose& pose) {
  json out = {{"shoulder_angle", JsonNumber(pose.shoulder_angle_rad)},
              {"elbow_angle", JsonNumber(pose.elbow_angle_rad)},
              {"end_x", JsonNumber(pose.end.x)},
              {"end_y", JsonNumber(pose.end.y)}};
  if (pose.elbow) {
    out["elbow_x"] = JsonNumber(pose.elbow->x);
    out["elbow_y"] = JsonNumber(pose.elbow->y);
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

// Appends the case read from line `number`, named "line N" when it has no
// name; an error read from it names the line.
absl::Status AddCase(int number, absl::StatusOr<NamedCase> named,
                     std::vector<NamedCase>* cases) {
  if (!named.ok()) {
    return absl::InvalidArgumentError(
        text::Cat("line ", number, ": ", named.status().message()));
  }
  if (named->name.empty()) named->name = text::Cat("line ", number);
  cases->push_back(*std::move(named));
  return absl::OkStatus();
}

absl::StatusOr<std::vector<NamedCase>> ParseJsonl(
    const std::vector<std::pair<int, std::string_view>>& lines) {
  std::vector<NamedCase> cases;
  for (const auto& [number, line] : lines) {
    const json object = json::parse(line, nullptr, /*allow_exceptions=*/false);
    absl::StatusOr<NamedCase> named =
        object.is_discarded() ? absl::InvalidArgumentError("not valid JSON")
                              : CaseFromJson(object);
    const absl::Status added = AddCase(number, std::move(named), &cases);
    if (!added.ok()) return added;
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
    const absl::Status added = AddCase(number, std::move(named), &cases);
    if (!added.ok()) return added;
  }
  return cases;
}

}  // namespace

json JsonNumber(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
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
              {"miss_distance", JsonNumber(claim.miss_distance)}};
  if (claim.other_pose) out["other_pose"] = PoseToJson(*claim.other_pose);
  return out;
}

json Vec3ToJson(const Vec3& v) {
  return {
      {"x", JsonNumber(v.x)}, {"y", JsonNumber(v.y)}, {"z", JsonNumber(v.z)}};
}

json Claim3ToJson(const Claim3& claim) {
  json out = {{"outcome", OutcomeName(claim.outcome)},
              {"elbow", Vec3ToJson(claim.elbow)},
              {"end", Vec3ToJson(claim.end)},
              {"elbow_angle", JsonNumber(claim.elbow_angle_rad)},
              {"bend_normal", Vec3ToJson(claim.bend_normal)},
              {"miss_distance", JsonNumber(claim.miss_distance)}};
  if (claim.stretch_factor)
    out["stretch_factor"] = JsonNumber(*claim.stretch_factor);
  if (claim.soften_distance) {
    out["soften_distance"] = JsonNumber(*claim.soften_distance);
  }
  return out;
}

json JointsClaimToJson(const JointsClaim& claim) {
  return {{"outcome", OutcomeName(claim.outcome)},
          {"root_correction", QuatToJson(claim.root_correction)},
          {"elbow_correction", QuatToJson(claim.elbow_correction)},
          {"end_correction", QuatToJson(claim.end_correction)},
          {"elbow", Vec3ToJson(claim.elbow)},
          {"end", Vec3ToJson(claim.end)},
          {"elbow_angle", JsonNumber(claim.elbow_angle_rad)},
          {"miss_distance", JsonNumber(claim.miss_distance)},
          {"soften_distance", JsonNumber(claim.soften_distance)},
          {"root_joint", FrameToJson(claim.root_joint)},
          {"elbow_joint", FrameToJson(claim.elbow_joint)},
          {"end_joint", FrameToJson(claim.end_joint)}};
}

json JointsCaseToJson(const JointsCase& c) {
  json out = {{"root_joint", FrameToJson(c.root_joint)},
              {"elbow_joint", FrameToJson(c.elbow_joint)},
              {"end_joint", FrameToJson(c.end_joint)},
              {"target", Vec3ToJson(c.target)},
              {"pole", Vec3ToJson(c.pole)},
              {"elbow_axis", Vec3ToJson(c.elbow_axis)},
              {"twist_angle", JsonNumber(c.twist_angle_rad)},
              {"weight", JsonNumber(c.weight)},
              {"soften", JsonNumber(c.soften)},
              {"tolerance", JsonNumber(c.tolerance)},
              {"end_rotation_weight", JsonNumber(c.end_rotation_weight)}};
  if (c.elbow_limits) out["elbow_limits"] = HingeLimitsToJson(*c.elbow_limits);
  if (c.end_rotation) out["end_rotation"] = QuatToJson(*c.end_rotation);
  return out;
}

json Case3ToJson(const Case3& c) {
  json out = {
      {"root", Vec3ToJson(c.limb.root)}, {"upper", c.limb.upper_length},
      {"lower", c.limb.lower_length},    {"target", Vec3ToJson(c.target)},
      {"pole", Vec3ToJson(c.pole)},      {"tolerance", c.tolerance}};
  if (c.elbow_limits) out["elbow_limits"] = HingeLimitsToJson(*c.elbow_limits);
  return out;
}

}  // namespace ik::verify
