// Validation of ik.v1 requests; see request_validation.h for the contract.
#include "server/service/request_validation.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "ik/two_bone_joints.h"
#include "ik/two_bone_solver.h"
#include "server/service/proto_convert_joints.h"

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

// A point message's components, as the messages name them.
struct Component {
  std::string_view suffix;
  double value;
};

std::array<Component, 2> Components(const v1::Vec2& v) {
  return {{{".x", v.x()}, {".y", v.y()}}};
}

std::array<Component, 3> Components(const v1::Vec3& v) {
  return {{{".x", v.x()}, {".y", v.y()}, {".z", v.z()}}};
}

// Vec2 and Vec3: every component finite and bounded.
template <typename Point>
Check CheckPoint(std::string_view field, const Point& point) {
  for (const Component& component : Components(point)) {
    if (!IsBounded(component.value)) {
      return Violation{field, component.suffix, kBoundedRule, component.value};
    }
  }
  return std::nullopt;
}

Check CheckLength(std::string_view field, double value) {
  if (value > 0.0 && IsBounded(value)) return std::nullopt;
  return Violation{field, "", kLengthRule, value};
}

// Limb2 and Limb3 name their fields alike.
template <typename Limb>
Check CheckLimb(const Limb& limb) {
  if (Check c = CheckPoint("limb.root", limb.root())) return c;
  if (Check c = CheckLength("limb.upper_length", limb.upper_length())) return c;
  return CheckLength("limb.lower_length", limb.lower_length());
}

// One per-target array of a batch request, with its name in ik.proto.
struct NamedArray {
  std::string_view name;
  const google::protobuf::RepeatedField<double>& values;
};

// "a and b", "a, b and c": each array by `part` (its name or its length).
template <typename Part>
std::string Enumerate(std::span<const NamedArray> arrays, Part part) {
  std::string text;
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    if (i > 0) text += i + 1 == arrays.size() ? " and " : ", ";
    text += part(arrays[i]);
  }
  return text;
}

std::string NameOf(const NamedArray& array) { return std::string(array.name); }

std::string LengthOf(const NamedArray& array) {
  return std::to_string(array.values.size());
}

// The target arrays of a batch (planar x, y; spatial x, y, z) must be
// equally long: "target_x and target_y must have equal lengths, got 3 and 2".
Status CheckEqualLengths(std::span<const NamedArray> arrays) {
  for (const NamedArray& array : arrays) {
    if (array.values.size() == arrays.front().values.size()) continue;
    return Status(StatusCode::INVALID_ARGUMENT,
                  Enumerate(arrays, NameOf) + " must have equal lengths, got " +
                      Enumerate(arrays, LengthOf));
  }
  return Status::OK;
}

// The first entry of equally long `arrays`, target by target and array by
// array within a target, that is not finite and bounded ("target_y[7]").
Check CheckBoundedEntries(std::span<const NamedArray> arrays) {
  const int count = arrays.front().values.size();
  for (int i = 0; i < count; ++i) {
    for (const NamedArray& array : arrays) {
      const double value = array.values.Get(i);
      if (IsBounded(value)) continue;
      return Violation{array.name, "", kBoundedRule, value,
                       "[" + std::to_string(i) + "]"};
    }
  }
  return std::nullopt;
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
constexpr std::string_view kUnitIntervalRule = "must be in [0, 1]";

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

// soften, and a chain's weight and end_rotation_weight (NaN refused).
Check CheckUnitInterval(std::string_view field, double value) {
  if (value >= 0.0 && value <= 1.0) return std::nullopt;
  return Violation{field, "", kUnitIntervalRule, value};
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
  if (!c) c = CheckUnitInterval("soften", soften);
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

Status CheckBatchSize(std::size_t count, const BatchShape& shape,
                      const BatchLimits& limits) {
  const BindingCap cap = BindingCapOf(shape, limits);
  if (count <= cap.entries) return Status::OK;
  return Status(StatusCode::RESOURCE_EXHAUSTED,
                "batch of " + std::to_string(count) + " " +
                    std::string(shape.entries) + " exceeds the server's " +
                    std::string(cap.flag) + " of " +
                    std::to_string(cap.entries));
}

std::string FormatValue(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

Status ValidateSolveRequest(const v1::SolveRequest& request) {
  Check c = CheckLimb(request.limb());
  if (!c) c = CheckPoint("target", request.target());
  if (!c) c = CheckBend(request.bend());
  if (!c) c = CheckTolerance(request.tolerance());
  if (!c) c = CheckPoint("reference_direction", request.reference_direction());
  if (c) return InvalidArgument(*c);
  return CheckReachOptions(request.has_limits(), request.limits(),
                           request.stretch(), request.soften());
}

Status ValidateSolveBatchRequest(const v1::SolveBatchRequest& request,
                                 const BatchLimits& limits) {
  const std::array<NamedArray, 2> targets{
      {{"target_x", request.target_x()}, {"target_y", request.target_y()}}};
  if (Status status =
          CheckBatchSize(static_cast<std::size_t>(request.target_x_size()),
                         kSolveBatchShape, limits);
      !status.ok()) {
    return status;
  }
  if (Status status = CheckEqualLengths(targets); !status.ok()) return status;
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
  c = CheckBoundedEntries(targets);
  return c ? InvalidArgument(*c) : Status::OK;
}

// The spatial requests: the same rules and messages as the planar ones, over
// three coordinates, with a pole; elbow_limits instead of the planar limits.
namespace {

constexpr std::string_view kBendBoundRule = "must be finite and within [0, pi]";

Check CheckBendBound(std::string_view field, double value) {
  if (value >= 0.0 && value <= std::numbers::pi) return std::nullopt;
  return Violation{field, "", kBendBoundRule, value};
}

// elbow_limits of a spatial limb or a joint chain: each bound's rule, then
// min <= max, then the combinations limits refuse in SolveRequest too.
Status CheckElbowLimits(const v1::HingeLimits& limits, bool stretch_enabled,
                        double soften) {
  Check c = CheckBendBound("elbow_limits.min_angle", limits.min_angle());
  if (!c) c = CheckBendBound("elbow_limits.max_angle", limits.max_angle());
  if (c) return InvalidArgument(*c);
  if (limits.min_angle() > limits.max_angle()) {
    return InvalidArgument(
        "elbow_limits.min_angle must be <= elbow_limits.max_angle, got " +
        FormatValue(limits.min_angle()) + " > " +
        FormatValue(limits.max_angle()));
  }
  if (stretch_enabled) {
    return InvalidArgument(
        "elbow_limits cannot be combined with stretch, got stretch.enabled "
        "true");
  }
  if (soften > 0.0) {
    return InvalidArgument(
        "elbow_limits cannot be combined with soften, got soften " +
        FormatValue(soften));
  }
  return Status::OK;
}

}  // namespace

Status ValidateSolve3Request(const v1::Solve3Request& request) {
  Check c = CheckLimb(request.limb());
  if (!c) c = CheckPoint("target", request.target());
  if (!c) c = CheckPoint("pole", request.pole());
  if (!c) c = CheckTolerance(request.tolerance());
  if (c) return InvalidArgument(*c);
  if (Status status = CheckReachOptions(/*has_limits=*/false,
                                        v1::JointLimits::default_instance(),
                                        request.stretch(), request.soften());
      !status.ok() || !request.has_elbow_limits()) {
    return status;
  }
  return CheckElbowLimits(request.elbow_limits(), request.stretch().enabled(),
                          request.soften());
}

Status ValidateSolve3BatchRequest(const v1::Solve3BatchRequest& request,
                                  const BatchLimits& limits) {
  const std::array<NamedArray, 3> targets{{{"target_x", request.target_x()},
                                           {"target_y", request.target_y()},
                                           {"target_z", request.target_z()}}};
  const std::array<NamedArray, 3> poles{{{"pole_x", request.pole_x()},
                                         {"pole_y", request.pole_y()},
                                         {"pole_z", request.pole_z()}}};
  const int count = request.target_x_size();
  if (Status status = CheckBatchSize(static_cast<std::size_t>(count),
                                     kSolve3BatchShape, limits);
      !status.ok()) {
    return status;
  }
  if (Status status = CheckEqualLengths(targets); !status.ok()) return status;
  const bool no_poles = std::ranges::all_of(
      poles, [](const NamedArray& a) { return a.values.empty(); });
  const bool all_poles = std::ranges::all_of(
      poles, [count](const NamedArray& a) { return a.values.size() == count; });
  if (!no_poles && !all_poles) {
    return Status(
        StatusCode::INVALID_ARGUMENT,
        Enumerate(poles, NameOf) + " must be empty or as long as target_x (" +
            std::to_string(count) + "), got " + Enumerate(poles, LengthOf));
  }
  Check c = CheckLimb(request.limb());
  if (!c) c = CheckPoint("pole", request.pole());
  if (!c) c = CheckTolerance(request.tolerance());
  if (c) return InvalidArgument(*c);
  if (Status status = CheckReachOptions(/*has_limits=*/false,
                                        v1::JointLimits::default_instance(),
                                        request.stretch(), request.soften());
      !status.ok()) {
    return status;
  }
  if (request.has_elbow_limits()) {
    if (Status status =
            CheckElbowLimits(request.elbow_limits(),
                             request.stretch().enabled(), request.soften());
        !status.ok()) {
      return status;
    }
  }
  if (Status status =
          CheckAnswerFields(request.answer_fields(), /*spatial=*/true);
      !status.ok()) {
    return status;
  }
  c = CheckBoundedEntries(targets);
  if (!c && !no_poles) c = CheckBoundedEntries(poles);
  return c ? InvalidArgument(*c) : Status::OK;
}

// --- Joint frames (SolveJoints*) -------------------------------------------
// Each field on its own here, with the rules and messages above; the chain's
// geometry is the solver's (ValidateJointsRequest), checked once, there.
namespace {

// The names of a frame's fields ("root_joint.x_axis", ...), for the
// messages; literals, so that a Violation can view them.
struct FrameFieldNames {
  std::string_view x_axis, y_axis, z_axis, origin;
};
constexpr FrameFieldNames kRootJointNames{
    "root_joint.x_axis", "root_joint.y_axis", "root_joint.z_axis",
    "root_joint.origin"};
constexpr FrameFieldNames kElbowJointNames{
    "elbow_joint.x_axis", "elbow_joint.y_axis", "elbow_joint.z_axis",
    "elbow_joint.origin"};
constexpr FrameFieldNames kEndJointNames{"end_joint.x_axis", "end_joint.y_axis",
                                         "end_joint.z_axis",
                                         "end_joint.origin"};

Check CheckFrame(const FrameFieldNames& names, const v1::Frame3& frame) {
  if (Check c = CheckPoint(names.x_axis, frame.x_axis())) return c;
  if (Check c = CheckPoint(names.y_axis, frame.y_axis())) return c;
  if (Check c = CheckPoint(names.z_axis, frame.z_axis())) return c;
  return CheckPoint(names.origin, frame.origin());
}

Check CheckFinite(std::string_view field, double value) {
  if (std::isfinite(value)) return std::nullopt;
  return Violation{field, "", "must be finite", value};
}

std::array<Component, 4> Components(const v1::Quat& q) {
  return {{{".x", q.x()}, {".y", q.y()}, {".z", q.z()}, {".w", q.w()}}};
}

// Any finite quaternion (a zero one is the solver's to refuse).
Check CheckQuat(std::string_view field, const v1::Quat& q) {
  for (const Component& component : Components(q)) {
    if (!std::isfinite(component.value)) {
      return Violation{field, component.suffix, "must be finite",
                       component.value};
    }
  }
  return std::nullopt;
}

}  // namespace

Status ValidateSolveJointsRequest(const v1::SolveJointsRequest& request) {
  Check c = CheckFrame(kRootJointNames, request.root_joint());
  if (!c) c = CheckFrame(kElbowJointNames, request.elbow_joint());
  if (!c) c = CheckFrame(kEndJointNames, request.end_joint());
  if (!c) c = CheckPoint("target", request.target());
  if (!c) c = CheckPoint("pole", request.pole());
  if (!c) c = CheckPoint("elbow_axis", request.elbow_axis());
  if (!c) c = CheckFinite("twist_angle", request.twist_angle());
  if (!c) c = CheckUnitInterval("weight", request.weight());
  if (!c) c = CheckUnitInterval("soften", request.soften());
  if (!c) c = CheckTolerance(request.tolerance());
  if (!c) c = CheckQuat("end_rotation", request.end_rotation());
  if (!c) {
    c = CheckUnitInterval("end_rotation_weight", request.end_rotation_weight());
  }
  if (c) return InvalidArgument(*c);
  if (request.has_elbow_limits()) {
    if (Status status =
            CheckElbowLimits(request.elbow_limits(),
                             /*stretch_enabled=*/false, request.soften());
        !status.ok()) {
      return status;
    }
  }
  if (const std::optional<JointsInputError> error =
          ValidateJointsRequest(ToDomain(request))) {
    return InvalidArgument(error->message);
  }
  return Status::OK;
}

Status ValidateSolveJointsBatchRequest(
    const v1::SolveJointsBatchRequest& request, const BatchLimits& limits) {
  if (Status status =
          CheckBatchSize(static_cast<std::size_t>(request.chains_size()),
                         kSolveJointsBatchShape, limits);
      !status.ok()) {
    return status;
  }
  for (int i = 0; i < request.chains_size(); ++i) {
    if (Status status = ValidateSolveJointsRequest(request.chains(i));
        !status.ok()) {
      return Status(status.error_code(), "chains[" + std::to_string(i) + "]." +
                                             status.error_message());
    }
  }
  return Status::OK;
}

}  // namespace ik::server
