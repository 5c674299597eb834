#include "client/format.h"

#include <google/protobuf/util/json_util.h>

#include <charconv>
#include <cmath>
#include <numbers>

namespace ik::client {
namespace {

void PoseToDegrees(ik::v1::Pose2* pose) {
  constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;
  pose->set_shoulder_angle(pose->shoulder_angle() * kDegreesPerRadian);
  pose->set_elbow_angle(pose->elbow_angle() * kDegreesPerRadian);
}

std::string FormatPoint(const ik::v1::Vec2& point) {
  return "(" + FormatNumber(point.x()) + ", " + FormatNumber(point.y()) + ")";
}

void AppendPose(const ik::v1::Pose2& pose, const char* unit, std::string* out) {
  *out += "  shoulder_angle: " + FormatNumber(pose.shoulder_angle()) + " " +
          unit + "\n";
  *out += "  elbow_angle:    " + FormatNumber(pose.elbow_angle()) + " " + unit +
          "\n";
  *out += "  elbow:          " + FormatPoint(pose.elbow()) + "\n";
  *out += "  end:            " + FormatPoint(pose.end()) + "\n";
}

}  // namespace

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string OutcomeName(int outcome) {
  if (!ik::v1::Outcome_IsValid(outcome)) return std::to_string(outcome);
  return ik::v1::Outcome_Name(static_cast<ik::v1::Outcome>(outcome));
}

void ConvertAnglesToDegrees(ik::v1::SolveResponse* response) {
  if (response->has_pose()) PoseToDegrees(response->mutable_pose());
  if (response->has_other_pose()) PoseToDegrees(response->mutable_other_pose());
}

std::string FormatSolveText(const ik::v1::SolveResponse& response,
                            AngleUnit unit, ShownFields shown) {
  const char* unit_name = unit == AngleUnit::kDegrees ? "deg" : "rad";
  std::string out =
      "outcome:          " + OutcomeName(response.outcome()) + "\n";
  out += "pose (requested bend):\n";
  AppendPose(response.pose(), unit_name, &out);
  out += "miss_distance:    " + FormatNumber(response.miss_distance()) + "\n";
  if (shown.stretch_factor) {
    out +=
        "stretch_factor:   " + FormatNumber(response.stretch_factor()) + "\n";
  }
  if (shown.soften_distance) {
    out +=
        "soften_distance:  " + FormatNumber(response.soften_distance()) + "\n";
  }
  if (response.has_other_pose()) {
    out += "other_pose (opposite bend):\n";
    AppendPose(response.other_pose(), unit_name, &out);
  }
  return out;
}

absl::StatusOr<std::string> FormatJson(
    const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string json;
  const auto status =
      google::protobuf::util::MessageToJsonString(message, &json, options);
  if (!status.ok()) {
    return absl::InternalError("JSON output failed: " +
                               std::string(status.message()));
  }
  return json + "\n";
}

CommandResult WriteAnswer(const google::protobuf::Message& response, bool json,
                          const std::string& text, std::ostream& out) {
  if (json) {
    const absl::StatusOr<std::string> formatted = FormatJson(response);
    if (!formatted.ok()) {
      return CommandResult::Failure(std::string(formatted.status().message()));
    }
    out << *formatted;
  } else {
    out << text;
  }
  out.flush();
  if (!out) return CommandResult::Failure("writing the answer failed");
  return CommandResult::Ok();
}

}  // namespace ik::client
