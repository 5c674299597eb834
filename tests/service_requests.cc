// Requests shared by the gRPC and HTTP service tests.
#include "tests/service_requests.h"

#include <cmath>

namespace ik::testing {

void FillPlanarLimb(v1::Limb2* limb) {
  limb->mutable_root()->set_x(1.5);
  limb->mutable_root()->set_y(-2);
  limb->set_upper_length(104);
  limb->set_lower_length(185);
}

v1::SolveRequest PlanarRequest(double x, double y, v1::Bend bend) {
  v1::SolveRequest request;
  FillPlanarLimb(request.mutable_limb());
  request.mutable_target()->set_x(x);
  request.mutable_target()->set_y(y);
  request.set_bend(bend);
  return request;
}

void SetVec3(v1::Vec3* out, double x, double y, double z) {
  out->set_x(x);
  out->set_y(y);
  out->set_z(z);
}

v1::Solve3BatchRequest SpreadSolve3Batch(std::size_t n, bool per_target_poles) {
  v1::Solve3BatchRequest batch;
  SetVec3(batch.mutable_limb()->mutable_root(), 1.5, -2, 0.5);
  batch.mutable_limb()->set_upper_length(104);
  batch.mutable_limb()->set_lower_length(185);
  SetVec3(batch.mutable_pole(), 0, 0, 80);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i);
    batch.add_target_x(std::cos(t) * static_cast<double>(i % 350));
    batch.add_target_y(std::sin(t) * static_cast<double>(i % 300));
    batch.add_target_z(std::cos(3 * t) * 100);
    if (per_target_poles) {
      batch.add_pole_x(std::sin(t) * 50);
      batch.add_pole_y(-30);
      batch.add_pole_z(std::cos(t) * 50);
    }
  }
  return batch;
}

namespace {

void SetFrame(v1::Frame3* frame, double origin_x) {
  SetVec3(frame->mutable_x_axis(), 1, 0, 0);
  SetVec3(frame->mutable_y_axis(), 0, 1, 0);
  SetVec3(frame->mutable_z_axis(), 0, 0, 1);
  SetVec3(frame->mutable_origin(), origin_x, 0, 0);
}

}  // namespace

v1::SolveJointsRequest StraightArmJointsRequest() {
  v1::SolveJointsRequest request;
  SetFrame(request.mutable_root_joint(), 0);
  SetFrame(request.mutable_elbow_joint(), 104);
  SetFrame(request.mutable_end_joint(), 289);
  SetVec3(request.mutable_target(), 225, 0, 0);
  SetVec3(request.mutable_pole(), 0, 100, 0);
  return request;
}

v1::SolveJointsBatchRequest SpreadSolveJointsBatch(std::size_t n,
                                                   bool every_option) {
  v1::SolveJointsBatchRequest batch;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i);
    v1::SolveJointsRequest* chain = batch.add_chains();
    *chain = StraightArmJointsRequest();
    SetVec3(chain->mutable_target(), std::cos(t) * static_cast<double>(i % 350),
            std::sin(t) * static_cast<double>(i % 300), std::cos(3 * t) * 100);
    SetVec3(chain->mutable_pole(), std::sin(t) * 50, -30, std::cos(t) * 50);
    if (!every_option) continue;
    SetVec3(chain->mutable_elbow_axis(), 0.1, 0.2, 1);
    chain->set_twist_angle(0.25 * std::sin(t));
    chain->set_weight(0.75);
    chain->set_tolerance(1e-6);
    chain->mutable_elbow_limits()->set_min_angle(0.2);
    chain->mutable_elbow_limits()->set_max_angle(2.5);
    chain->mutable_end_rotation()->set_x(0.1);
    chain->mutable_end_rotation()->set_y(-0.2);
    chain->mutable_end_rotation()->set_z(0.3);
    chain->mutable_end_rotation()->set_w(0.9);
    chain->set_end_rotation_weight(0.5);
  }
  return batch;
}

}  // namespace ik::testing
