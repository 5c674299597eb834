// Validation of ik.v1 requests; see request_validation.h for the contract.
#include "server/service/request_validation.h"

#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>

#include "ik/two_bone_solver.h"

namespace ik::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

// The first failed check: the field (a prefix and a suffix, so the name is
// only built when something failed), the rule it broke and the value. The
// success path allocates nothing.
struct Violation {
  std::string_view field;
  std::string_view field_suffix;
  std::string_view rule;
  double value;
  std::string index = {};  // "[i]" for batch elements
};

using Check = std::optional<Violation>;

// Rules, as the messages state them (kMaxMagnitude is 1e300).
constexpr std::string_view kBoundedRule =
    "must be finite with magnitude <= 1e+300";
constexpr std::string_view kLengthRule =
    "must be finite and > 0 (at most 1e+300)";
constexpr std::string_view kToleranceRule =
    "must be finite and >= 0 (0 = default, at most 1e+300)";
constexpr std::string_view kBendRule =
    "must be BEND_UNSPECIFIED, BEND_POSITIVE or BEND_NEGATIVE";
static_assert(kMaxMagnitude == 1e300, "update the rule texts above");

bool IsBounded(double value) {
  return std::isfinite(value) && std::abs(value) <= kMaxMagnitude;
}

Check CheckVec2(std::string_view field, const v1::Vec2& v) {
  if (!IsBounded(v.x())) return Violation{field, ".x", kBoundedRule, v.x()};
  if (!IsBounded(v.y())) return Violation{field, ".y", kBoundedRule, v.y()};
  return std::nullopt;
}

Check CheckLength(std::string_view field, double value) {
  if (value > 0.0 && IsBounded(value)) return std::nullopt;
  return Violation{field, "", kLengthRule, value};
}

Check CheckLimb(const v1::Limb2& limb) {
  if (Check c = CheckVec2("limb.root", limb.root())) return c;
  if (Check c = CheckLength("limb.upper_length", limb.upper_length())) return c;
  return CheckLength("limb.lower_length", limb.lower_length());
}

Check CheckTolerance(double value) {
  if (value >= 0.0 && IsBounded(value)) return std::nullopt;
  return Violation{"tolerance", "", kToleranceRule, value};
}

Check CheckBend(int bend) {
  if (v1::Bend_IsValid(bend)) return std::nullopt;
  return Violation{"bend", "", kBendRule, static_cast<double>(bend)};
}

constexpr std::string_view kAngleBoundRule =
    "must be finite and within [-pi, pi]";
constexpr std::string_view kMaxRatioRule = "must be finite and >= 1";
constexpr std::string_view kSoftenRule = "must be in [0, 1]";

// Each bound finite within [-pi, pi] (kLimitSlackRad is no licence to exceed
// it: the bounds are the caller's numbers).
Check CheckAngleBound(std::string_view field, double value) {
  if (std::isfinite(value) && std::abs(value) <= std::numbers::pi) {
    return std::nullopt;
  }
  return Violation{field, "", kAngleBoundRule, value};
}

Check CheckStretch(const v1::Stretch& stretch) {
  // A disabled Stretch is ignored, whatever its max_ratio.
  if (!stretch.enabled()) return std::nullopt;
  const double ratio = stretch.max_ratio();
  if (std::isfinite(ratio) && ratio >= 1.0) return std::nullopt;
  return Violation{"stretch.max_ratio", "", kMaxRatioRule, ratio};
}

Check CheckSoften(double soften) {
  if (soften >= 0.0 && soften <= 1.0) return std::nullopt;
  return Violation{"soften", "", kSoftenRule, soften};
}

Status InvalidArgument(std::string message) {
  return Status(StatusCode::INVALID_ARGUMENT, std::move(message));
}

Status InvalidArgument(const Violation& v) {
  std::string message;
  message.append(v.field).append(v.index).append(v.field_suffix);
  message.append(" ").append(v.rule).append(", got ");
  message.append(FormatValue(v.value));
  return Status(StatusCode::INVALID_ARGUMENT, std::move(message));
}

// answer_fields of a batch request: every entry a BatchAnswerField this
// server knows other than UNSPECIFIED, ELBOW only for the spatial answer.
// The value is shown by name when it has one ("got BATCH_ANSWER_FIELD_ELBOW
// (4)"), else as a number.
Status CheckAnswerFields(const google::protobuf::RepeatedField<int>& fields,
                         bool spatial) {
  for (int i = 0; i < fields.size(); ++i) {
    const int field = fields.Get(i);
    const bool allowed = v1::BatchAnswerField_IsValid(field) &&
                         field != v1::BATCH_ANSWER_FIELD_UNSPECIFIED &&
                         (spatial || field != v1::BATCH_ANSWER_FIELD_ELBOW);
    if (allowed) continue;
    std::string value = std::to_string(field);
    if (v1::BatchAnswerField_IsValid(field)) {
      value =
          v1::BatchAnswerField_Name(static_cast<v1::BatchAnswerField>(field)) +
          " (" + value + ")";
    }
    return Status(
        StatusCode::INVALID_ARGUMENT,
        "answer_fields[" + std::to_string(i) +
            "] must be one of BATCH_ANSWER_FIELD_OUTCOME, _ANGLES, _END, " +
            (spatial ? "_ELBOW, " : "") +
            "_MISS_DISTANCE, _STRETCH_FACTOR or _SOFTEN_DISTANCE, got " +
            value);
  }
  return Status::OK;
}

// Limits, stretch and soften, shared by Solve and SolveBatch: each field's
// own rule first, then min <= max, then the combinations this version
// refuses.
Status CheckReachOptions(bool has_limits, const v1::JointLimits& limits,
                         const v1::Stretch& stretch, double soften) {
  Check c;
  if (has_limits) {
    if (!c) c = CheckAngleBound("limits.shoulder_min", limits.shoulder_min());
    if (!c) c = CheckAngleBound("limits.shoulder_max", limits.shoulder_max());
    if (!c) c = CheckAngleBound("limits.elbow_min", limits.elbow_min());
    if (!c) c = CheckAngleBound("limits.elbow_max", limits.elbow_max());
  }
  if (!c) c = CheckStretch(stretch);
  if (!c) c = CheckSoften(soften);
  if (c) return InvalidArgument(*c);
  if (has_limits) {
    if (limits.shoulder_min() > limits.shoulder_max()) {
      return InvalidArgument(
          "limits.shoulder_min must be <= limits.shoulder_max, got " +
          FormatValue(limits.shoulder_min()) + " > " +
          FormatValue(limits.shoulder_max()));
    }
    if (limits.elbow_min() > limits.elbow_max()) {
      return InvalidArgument(
          "limits.elbow_min must be <= limits.elbow_max, got " +
          FormatValue(limits.elbow_min()) + " > " +
          FormatValue(limits.elbow_max()));
    }
    if (stretch.enabled()) {
      return InvalidArgument(
          "limits cannot be combined with stretch, got stretch.enabled true");
    }
    if (soften > 0.0) {
      return InvalidArgument(
          "limits cannot be combined with soften, got soften " +
          FormatValue(soften));
    }
  }
  if (stretch.enabled() && soften > 0.0) {
    return InvalidArgument(
        "stretch cannot be combined with soften, got soften " +
        FormatValue(soften));
  }
  return Status::OK;
}

}  // namespace

Status CheckBatchSize(std::size_t targets, std::size_t max_batch) {
  if (targets <= max_batch) return Status::OK;
  return Status(StatusCode::RESOURCE_EXHAUSTED,
                "batch of " + std::to_string(targets) +
                    " targets exceeds the server's --max-batch of " +
                    std::to_string(max_batch));
}

std::string FormatValue(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

Status ValidateSolveRequest(const v1::SolveRequest& request) {
  Check c = CheckLimb(request.limb());
  if (!c) c = CheckVec2("target", request.target());
  if (!c) c = CheckBend(request.bend());
  if (!c) c = CheckTolerance(request.tolerance());
  if (!c) c = CheckVec2("reference_direction", request.reference_direction());
  if (c) return InvalidArgument(*c);
  return CheckReachOptions(request.has_limits(), request.limits(),
                           request.stretch(), request.soften());
}

Status ValidateSolveBatchRequest(const v1::SolveBatchRequest& request,
                                 std::size_t max_batch) {
  const std::size_t count = static_cast<std::size_t>(request.target_x_size());
  if (Status status = CheckBatchSize(count, max_batch); !status.ok()) {
    return status;
  }
  if (request.target_y_size() != request.target_x_size()) {
    return Status(StatusCode::INVALID_ARGUMENT,
                  "target_x and target_y must have equal lengths, got " +
                      std::to_string(request.target_x_size()) + " and " +
                      std::to_string(request.target_y_size()));
  }
  Check c = CheckLimb(request.limb());
  if (!c) c = CheckBend(request.bend());
  if (!c) c = CheckTolerance(request.tolerance());
  if (c) return InvalidArgument(*c);
  if (Status status = CheckReachOptions(request.has_limits(), request.limits(),
                                        request.stretch(), request.soften());
      !status.ok()) {
    return status;
  }
  if (Status status =
          CheckAnswerFields(request.answer_fields(), /*spatial=*/false);
      !status.ok()) {
    return status;
  }
  for (std::size_t i = 0; i < count; ++i) {
    const double x = request.target_x(static_cast<int>(i));
    const double y = request.target_y(static_cast<int>(i));
    if (IsBounded(x) && IsBounded(y)) continue;
    const bool bad_x = !IsBounded(x);
    return InvalidArgument({bad_x ? "target_x" : "target_y", "", kBoundedRule,
                            bad_x ? x : y, "[" + std::to_string(i) + "]"});
  }
  return Status::OK;
}

}  // namespace ik::server

// --- Spatial limb (Solve3*) -------------------------------------------------
// Same rules and messages as the planar requests (stretch and soften through
// CheckReachOptions, with no limits).
namespace ik::server {
namespace {

Check CheckVec3(std::string_view field, const v1::Vec3& v) {
  if (!IsBounded(v.x())) return Violation{field, ".x", kBoundedRule, v.x()};
  if (!IsBounded(v.y())) return Violation{field, ".y", kBoundedRule, v.y()};
  if (!IsBounded(v.z())) return Violation{field, ".z", kBoundedRule, v.z()};
  return std::nullopt;
}

Check CheckLimb3(const v1::Limb3& limb) {
  if (Check c = CheckVec3("limb.root", limb.root())) return c;
  if (Check c = CheckLength("limb.upper_length", limb.upper_length())) return c;
  return CheckLength("limb.lower_length", limb.lower_length());
}

// The first element of equally long arrays `xs`, `ys`, `zs` (named
// `<prefix>_x` ...) that is not finite and bounded.
Check CheckPoints(std::string_view x_name, std::string_view y_name,
                  std::string_view z_name,
                  const google::protobuf::RepeatedField<double>& xs,
                  const google::protobuf::RepeatedField<double>& ys,
                  const google::protobuf::RepeatedField<double>& zs) {
  for (int i = 0; i < xs.size(); ++i) {
    const double x = xs.Get(i), y = ys.Get(i), z = zs.Get(i);
    if (IsBounded(x) && IsBounded(y) && IsBounded(z)) continue;
    const bool bad_x = !IsBounded(x), bad_y = !bad_x && !IsBounded(y);
    return Violation{bad_x   ? x_name
                     : bad_y ? y_name
                             : z_name,
                     "", kBoundedRule,
                     bad_x   ? x
                     : bad_y ? y
                             : z,
                     "[" + std::to_string(i) + "]"};
  }
  return std::nullopt;
}

}  // namespace

Status ValidateSolve3Request(const v1::Solve3Request& request) {
  Check c = CheckLimb3(request.limb());
  if (!c) c = CheckVec3("target", request.target());
  if (!c) c = CheckVec3("pole", request.pole());
  if (!c) c = CheckTolerance(request.tolerance());
  if (c) return InvalidArgument(*c);
  return CheckReachOptions(/*has_limits=*/false,
                           v1::JointLimits::default_instance(),
                           request.stretch(), request.soften());
}

Status ValidateSolve3BatchRequest(const v1::Solve3BatchRequest& request,
                                  std::size_t max_batch) {
  const std::size_t count = static_cast<std::size_t>(request.target_x_size());
  if (Status status = CheckBatchSize(count, max_batch); !status.ok()) {
    return status;
  }
  if (request.target_y_size() != request.target_x_size() ||
      request.target_z_size() != request.target_x_size()) {
    return Status(StatusCode::INVALID_ARGUMENT,
                  "target_x, target_y and target_z must have equal lengths, "
                  "got " +
                      std::to_string(request.target_x_size()) + ", " +
                      std::to_string(request.target_y_size()) + " and " +
                      std::to_string(request.target_z_size()));
  }
  const bool no_poles = request.pole_x_size() == 0 &&
                        request.pole_y_size() == 0 &&
                        request.pole_z_size() == 0;
  const bool all_poles = request.pole_x_size() == request.target_x_size() &&
                         request.pole_y_size() == request.target_x_size() &&
                         request.pole_z_size() == request.target_x_size();
  if (!no_poles && !all_poles) {
    return Status(StatusCode::INVALID_ARGUMENT,
                  "pole_x, pole_y and pole_z must be empty or as long as "
                  "target_x (" +
                      std::to_string(request.target_x_size()) + "), got " +
                      std::to_string(request.pole_x_size()) + ", " +
                      std::to_string(request.pole_y_size()) + " and " +
                      std::to_string(request.pole_z_size()));
  }
  Check c = CheckLimb3(request.limb());
  if (!c) c = CheckVec3("pole", request.pole());
  if (!c) c = CheckTolerance(request.tolerance());
  if (c) return InvalidArgument(*c);
  if (Status status = CheckReachOptions(/*has_limits=*/false,
                                        v1::JointLimits::default_instance(),
                                        request.stretch(), request.soften());
      !status.ok()) {
    return status;
  }
  if (Status status =
          CheckAnswerFields(request.answer_fields(), /*spatial=*/true);
      !status.ok()) {
    return status;
  }
  if (!c) {
    c = CheckPoints("target_x", "target_y", "target_z", request.target_x(),
                    request.target_y(), request.target_z());
  }
  if (!c && !no_poles) {
    c = CheckPoints("pole_x", "pole_y", "pole_z", request.pole_x(),
                    request.pole_y(), request.pole_z());
  }
  return c ? InvalidArgument(*c) : Status::OK;
}

}  // namespace ik::server
