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

}  // namespace ik::testing
