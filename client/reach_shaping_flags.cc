// Parsing of --limits, --stretch and --soften; see reach_shaping_flags.h.
#include "client/reach_shaping_flags.h"

#include <array>
#include <numbers>
#include <string_view>

#include "client/options.h"

namespace ik::client {
namespace {

// N comma-separated finite numbers.
template <std::size_t N>
bool ParseNumbers(std::string_view text, std::array<double, N>* values) {
  for (std::size_t i = 0; i < N; ++i) {
    const std::size_t comma = text.find(',');
    if ((comma == std::string_view::npos) != (i == N - 1)) return false;
    const absl::StatusOr<double> value =
        ParseFiniteNumber("", text.substr(0, comma));
    if (!value.ok()) return false;
    (*values)[i] = value.value();
    if (i < N - 1) text.remove_prefix(comma + 1);
  }
  return true;
}

const char* UnitName(AngleUnit unit) {
  return unit == AngleUnit::kDegrees ? "degrees" : "radians";
}

double ToRadians(double value, AngleUnit unit) {
  return unit == AngleUnit::kDegrees ? value / 180.0 * std::numbers::pi : value;
}

template <typename Request>
void Fill(const ReachShaping& options, Request* request) {
  if (options.has_limits) {
    ik::v1::JointLimits* limits = request->mutable_limits();
    limits->set_shoulder_min(options.shoulder_min_rad);
    limits->set_shoulder_max(options.shoulder_max_rad);
    limits->set_elbow_min(options.elbow_min_rad);
    limits->set_elbow_max(options.elbow_max_rad);
  }
  if (options.stretch) {
    request->mutable_stretch()->set_enabled(true);
    request->mutable_stretch()->set_max_ratio(options.stretch_max_ratio);
  }
  request->set_soften(options.soften);
}

}  // namespace

absl::StatusOr<ReachShaping> ParseReachShaping(const ReachShapingFlags& flags,
                                               AngleUnit limits_unit) {
  ReachShaping options;
  if (flags.limits_given) {
    std::array<double, 4> values;
    if (!ParseNumbers(flags.limits, &values)) {
      return absl::InvalidArgumentError(
          std::string("--limits: expected SMIN,SMAX,EMIN,EMAX (four finite "
                      "numbers, ") +
          UnitName(limits_unit) + "), got " + Quoted(flags.limits));
    }
    for (double& value : values) value = ToRadians(value, limits_unit);
    options.has_limits = true;
    options.shoulder_min_rad = values[0];
    options.shoulder_max_rad = values[1];
    options.elbow_min_rad = values[2];
    options.elbow_max_rad = values[3];
  }
  if (flags.elbow_limits_given) {
    std::array<double, 2> values;
    if (!ParseNumbers(flags.elbow_limits, &values)) {
      return absl::InvalidArgumentError(
          std::string(
              "--elbow-limits: expected MIN,MAX (two finite numbers, ") +
          UnitName(limits_unit) + "), got " + Quoted(flags.elbow_limits));
    }
    options.has_elbow_limits = true;
    options.elbow_min_angle_rad = ToRadians(values[0], limits_unit);
    options.elbow_max_angle_rad = ToRadians(values[1], limits_unit);
  }
  if (flags.stretch_given) {
    const absl::StatusOr<double> ratio =
        ParseFiniteNumber("--stretch", flags.stretch);
    if (!ratio.ok()) return ratio.status();
    options.stretch = true;
    options.stretch_max_ratio = ratio.value();
  }
  if (flags.soften_given) {
    const absl::StatusOr<double> soften =
        ParseFiniteNumber("--soften", flags.soften);
    if (!soften.ok()) return soften.status();
    options.soften = soften.value();
  }
  return options;
}

void FillReachShaping(const ReachShaping& options,
                      ik::v1::SolveRequest* request) {
  Fill(options, request);
}

void FillReachShaping(const ReachShaping& options,
                      ik::v1::SolveBatchRequest* request) {
  Fill(options, request);
}

}  // namespace ik::client
