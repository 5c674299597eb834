// Conversion between the joint-frame ik.v1 messages and solver types.
#include "server/service/proto_convert_joints.h"

#include "server/service/proto_convert.h"
#include "server/service/proto_convert_3d.h"

namespace ik::server {

Frame3 ToDomain(const v1::Frame3& frame) {
  return {.x_axis = ToDomain(frame.x_axis()),
          .y_axis = ToDomain(frame.y_axis()),
          .z_axis = ToDomain(frame.z_axis()),
          .origin = ToDomain(frame.origin())};
}

Quat ToDomain(const v1::Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }

JointsRequest ToDomain(const v1::SolveJointsRequest& request) {
  JointsRequest domain;
  domain.root_joint = ToDomain(request.root_joint());
  domain.elbow_joint = ToDomain(request.elbow_joint());
  domain.end_joint = ToDomain(request.end_joint());
  domain.target = ToDomain(request.target());
  domain.pole = ToDomain(request.pole());
  if (request.has_elbow_axis()) {
    domain.elbow_axis = ToDomain(request.elbow_axis());
  }
  domain.twist_angle_rad = request.twist_angle();
  if (request.has_weight()) domain.weight = request.weight();
  domain.soften = request.soften();
  domain.tolerance = request.tolerance();
  if (request.has_elbow_limits()) {
    domain.elbow_limits = ToDomain(request.elbow_limits());
  }
  if (request.has_end_rotation()) {
    domain.end_rotation = ToDomain(request.end_rotation());
  }
  if (request.has_end_rotation_weight()) {
    domain.end_rotation_weight = request.end_rotation_weight();
  }
  return domain;
}

void ToProto(const Frame3& frame, v1::Frame3* out) {
  ToProto(frame.x_axis, out->mutable_x_axis());
  ToProto(frame.y_axis, out->mutable_y_axis());
  ToProto(frame.z_axis, out->mutable_z_axis());
  ToProto(frame.origin, out->mutable_origin());
}

void ToProto(const Quat& q, v1::Quat* out) {
  out->set_x(q.x);
  out->set_y(q.y);
  out->set_z(q.z);
  out->set_w(q.w);
}

void ToProto(const JointsSolution& solution, v1::SolveJointsResponse* out) {
  out->set_outcome(ToProto(solution.outcome));
  ToProto(solution.root_correction, out->mutable_root_correction());
  ToProto(solution.elbow_correction, out->mutable_elbow_correction());
  ToProto(solution.end_correction, out->mutable_end_correction());
  ToProto(solution.elbow, out->mutable_elbow());
  ToProto(solution.end, out->mutable_end());
  out->set_elbow_angle(solution.elbow_angle_rad);
  out->set_miss_distance(solution.miss_distance);
  out->set_soften_distance(solution.soften_distance);
  ToProto(solution.root_joint, out->mutable_root_joint());
  ToProto(solution.elbow_joint, out->mutable_elbow_joint());
  ToProto(solution.end_joint, out->mutable_end_joint());
}

}  // namespace ik::server
