// Validation of ik.v1 requests; see request_validation.h for the contract.
#include "server/request_validation.h"

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

#include "solver/two_bone_solver.h"

namespace ik::server {
namespace {

using grpc::Status;
using grpc::StatusCode;

// The first failed check, as a field name and the rule it broke.
struct Violation {
  std::string field;
  std::string rule;
  double value;
};

using Check = std::optional<Violation>;

const std::string kBoundedRule =
    "must be finite with magnitude <= " + FormatValue(kMaxMagnitude);

bool IsBounded(double value) {
  return std::isfinite(value) && std::abs(value) <= kMaxMagnitude;
}

Check CheckCoordinate(std::string field, double value) {
  if (IsBounded(value)) return std::nullopt;
  return Violation{std::move(field), kBoundedRule, value};
}

Check CheckVec2(const std::string& field, const v1::Vec2& v) {
  if (Check c = CheckCoordinate(field + ".x", v.x())) return c;
  return CheckCoordinate(field + ".y", v.y());
}

Check CheckLength(std::string field, double value) {
  if (value > 0.0 && IsBounded(value)) return std::nullopt;
  return Violation{std::move(field),
                   "must be finite and > 0 (at most " +
                       FormatValue(kMaxMagnitude) + ")",
                   value};
}

Check CheckLimb(const v1::Limb2& limb) {
  if (Check c = CheckVec2("limb.root", limb.root())) return c;
  if (Check c = CheckLength("limb.upper_length", limb.upper_length())) return c;
  return CheckLength("limb.lower_length", limb.lower_length());
}

Check CheckTolerance(double value) {
  if (value >= 0.0 && IsBounded(value)) return std::nullopt;
  return Violation{"tolerance",
                   "must be finite and >= 0 (0 = default, at most " +
                       FormatValue(kMaxMagnitude) + ")",
                   value};
}

Check CheckBend(int bend) {
  if (v1::Bend_IsValid(bend)) return std::nullopt;
  return Violation{"bend",
                   "must be BEND_UNSPECIFIED, BEND_POSITIVE or BEND_NEGATIVE",
                   static_cast<double>(bend)};
}

Status InvalidArgument(const Violation& v) {
  return Status(StatusCode::INVALID_ARGUMENT,
                v.field + " " + v.rule + ", got " + FormatValue(v.value));
}

}  // namespace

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
  return c ? InvalidArgument(*c) : Status::OK;
}

Status ValidateSolveBatchRequest(const v1::SolveBatchRequest& request,
                                 std::size_t max_batch) {
  const std::size_t count = static_cast<std::size_t>(request.target_x_size());
  if (count > max_batch) {
    return Status(StatusCode::RESOURCE_EXHAUSTED,
                  "batch of " + std::to_string(count) +
                      " targets exceeds the server's --max-batch of " +
                      std::to_string(max_batch));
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
  for (std::size_t i = 0; i < count; ++i) {
    const std::string index = "[" + std::to_string(i) + "]";
    if (!IsBounded(request.target_x(i))) {
      return InvalidArgument({"target_x" + index, kBoundedRule,
                              request.target_x(i)});
    }
    if (!IsBounded(request.target_y(i))) {
      return InvalidArgument({"target_y" + index, kBoundedRule,
                              request.target_y(i)});
    }
  }
  return Status::OK;
}

}  // namespace ik::server
