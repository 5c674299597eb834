// Conversion between the spatial ik.v1 messages and solver types.
#include "server/service/proto_convert_3d.h"

#include "server/service/proto_convert.h"

namespace ik::server {

Vec3 ToDomain(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

Limb3 ToDomain(const v1::Limb3& limb) {
  return {ToDomain(limb.root()), limb.upper_length(), limb.lower_length()};
}

HingeLimits ToDomain(const v1::HingeLimits& limits) {
  return {.min_angle_rad = limits.min_angle(),
          .max_angle_rad = limits.max_angle()};
}

namespace {

// Solve3Request and Solve3BatchRequest carry the same options, by the same
// names.
template <typename Request>
Solve3Options Solve3OptionsOf(const Request& request) {
  Solve3Options options = ReachShapingOptions<Solve3Options>(request);
  if (request.has_elbow_limits()) {
    options.elbow_limits = ToDomain(request.elbow_limits());
  }
  return options;
}

}  // namespace

Solve3Options ToSolve3Options(const v1::Solve3Request& request) {
  return Solve3OptionsOf(request);
}

Solve3Options ToSolve3Options(const v1::Solve3BatchRequest& request) {
  return Solve3OptionsOf(request);
}

void ToProto(Vec3 v, v1::Vec3* out) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}

void ToProto(const Solution3& solution, v1::Solve3Response* out) {
  out->set_outcome(ToProto(solution.outcome));
  ToProto(solution.elbow, out->mutable_elbow());
  ToProto(solution.end, out->mutable_end());
  out->set_elbow_angle(solution.elbow_angle_rad);
  ToProto(solution.bend_normal, out->mutable_bend_normal());
  out->set_miss_distance(solution.miss_distance);
  out->set_stretch_factor(solution.stretch_factor);
  out->set_soften_distance(solution.soften_distance);
}

}  // namespace ik::server
