// The spatial request path shared by the gRPC service and its tests.
#include "server/solve_3d_handlers.h"

#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "ik/two_bone_3d.h"
#include "server/proto_convert.h"
#include "server/proto_convert_3d.h"
#include "server/request_validation.h"

namespace ik::server {

grpc::Status HandleSolve3d(const v1::Solve3Request& request,
                           v1::Solve3Response* response) {
  if (grpc::Status status = ValidateSolve3dRequest(request); !status.ok()) {
    return status;
  }
  const Solution3 solution =
      SolveTwoBone3(ToDomain(request.limb()), ToDomain(request.target()),
                    ToDomain(request.pole()), ToSolve3Options(request));
  ToProto(solution, response);
  return grpc::Status::OK;
}

grpc::Status HandleSolve3dBatch(const v1::Solve3BatchRequest& request,
                                std::size_t max_batch,
                                const std::function<bool()>& cancelled,
                                v1::Solve3BatchResponse* response,
                                OutcomeCounts* counts) {
  if (grpc::Status status = ValidateSolve3dBatchRequest(request, max_batch);
      !status.ok()) {
    return status;
  }
  const std::size_t n = static_cast<std::size_t>(request.target_x_size());
  const Limb3 limb = ToDomain(request.limb());
  const Vec3 pole = ToDomain(request.pole());
  const Solve3Options options = ToSolve3Options(request);
  const Batch3Points targets{View(request.target_x()), View(request.target_y()),
                             View(request.target_z())};
  const Batch3Points poles{View(request.pole_x()), View(request.pole_y()),
                           View(request.pole_z())};
  const bool per_target_poles = !poles.x.empty();
  std::vector<Outcome> outcomes(n);
  const Batch3Output output{outcomes,
                            Packed(response->mutable_elbow_x(), n),
                            Packed(response->mutable_elbow_y(), n),
                            Packed(response->mutable_elbow_z(), n),
                            Packed(response->mutable_end_x(), n),
                            Packed(response->mutable_end_y(), n),
                            Packed(response->mutable_end_z(), n),
                            Packed(response->mutable_elbow_angle(), n),
                            Packed(response->mutable_miss_distance(), n),
                            Packed(response->mutable_stretch_factor(),
                                   options.stretch.enabled ? n : 0),
                            Packed(response->mutable_soften_distance(),
                                   options.soften > 0.0 ? n : 0)};
  const auto part = [](std::span<double> s, std::size_t begin,
                       std::size_t size) {
    return s.empty() ? s : s.subspan(begin, size);
  };
  for (std::size_t begin = 0; begin < n; begin += kBatchChunk) {
    if (cancelled && cancelled()) {
      response->Clear();
      return grpc::Status(grpc::StatusCode::CANCELLED,
                          "batch cancelled after " + std::to_string(begin) +
                              " of " + std::to_string(n) + " targets");
    }
    const std::size_t size = std::min(kBatchChunk, n - begin);
    const Batch3Points chunk_targets{targets.x.subspan(begin, size),
                                     targets.y.subspan(begin, size),
                                     targets.z.subspan(begin, size)};
    const Batch3Points chunk_poles =
        per_target_poles ? Batch3Points{poles.x.subspan(begin, size),
                                        poles.y.subspan(begin, size),
                                        poles.z.subspan(begin, size)}
                         : Batch3Points{};
    SolveTwoBone3Batch(
        limb, chunk_targets, pole, chunk_poles, options,
        {output.outcome.subspan(begin, size),
         output.elbow_x.subspan(begin, size),
         output.elbow_y.subspan(begin, size),
         output.elbow_z.subspan(begin, size), output.end_x.subspan(begin, size),
         output.end_y.subspan(begin, size), output.end_z.subspan(begin, size),
         output.elbow_angle_rad.subspan(begin, size),
         output.miss_distance.subspan(begin, size),
         part(output.stretch_factor, begin, size),
         part(output.soften_distance, begin, size)});
  }
  auto* outcome_field = response->mutable_outcome();
  outcome_field->Resize(static_cast<int>(n), v1::OUTCOME_UNSPECIFIED);
  for (std::size_t i = 0; i < n; ++i) {
    outcome_field->Set(static_cast<int>(i), ToProto(outcomes[i]));
    ++(*counts)[static_cast<std::size_t>(outcomes[i])];
  }
  return grpc::Status::OK;
}

}  // namespace ik::server
