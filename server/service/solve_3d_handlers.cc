// The spatial request path shared by the gRPC service and its tests.
#include "server/service/solve_3d_handlers.h"

#include <span>
#include <vector>

#include "ik/two_bone_3d.h"
#include "server/service/proto_convert.h"
#include "server/service/proto_convert_3d.h"
#include "server/service/request_validation.h"

namespace ik::server {

grpc::Status HandleSolve3(const v1::Solve3Request& request,
                          v1::Solve3Response* response) {
  if (grpc::Status status = ValidateSolve3Request(request); !status.ok()) {
    return status;
  }
  const Solution3 solution =
      SolveTwoBone3(ToDomain(request.limb()), ToDomain(request.target()),
                    ToDomain(request.pole()), ToSolve3Options(request));
  ToProto(solution, response);
  return grpc::Status::OK;
}

grpc::Status HandleSolve3Batch(const v1::Solve3BatchRequest& request,
                               const BatchLimits& limits,
                               const std::function<bool()>& cancelled,
                               v1::Solve3BatchResponse* response,
                               OutcomeCounts* counts) {
  if (grpc::Status status = ValidateSolve3BatchRequest(request, limits);
      !status.ok()) {
    return status;
  }
  const std::size_t n = static_cast<std::size_t>(request.target_x_size());
  const Limb3 limb = ToDomain(request.limb());
  const Vec3 pole = ToDomain(request.pole());
  const Solve3Options options = ToSolve3Options(request);
  const BatchAnswerSelection asked = SelectBatchAnswer(request.answer_fields());
  const auto size_if = [n](bool wanted) { return wanted ? n : 0; };
  const Batch3Points targets{View(request.target_x()), View(request.target_y()),
                             View(request.target_z())};
  const Batch3Points poles{View(request.pole_x()), View(request.pole_y()),
                           View(request.pole_z())};
  const bool per_target_poles = !poles.x.empty();
  std::vector<Outcome> outcomes(n);
  const Batch3Output output{
      outcomes,
      Packed(response->mutable_elbow_x(), size_if(asked.elbow)),
      Packed(response->mutable_elbow_y(), size_if(asked.elbow)),
      Packed(response->mutable_elbow_z(), size_if(asked.elbow)),
      Packed(response->mutable_end_x(), size_if(asked.end)),
      Packed(response->mutable_end_y(), size_if(asked.end)),
      Packed(response->mutable_end_z(), size_if(asked.end)),
      Packed(response->mutable_elbow_angle(), size_if(asked.angles)),
      Packed(response->mutable_miss_distance(), size_if(asked.miss_distance)),
      Packed(response->mutable_stretch_factor(),
             size_if(asked.stretch_factor && options.stretch.enabled)),
      Packed(response->mutable_soften_distance(),
             size_if(asked.soften_distance && options.soften > 0.0))};
  const auto points = [](const Batch3Points& p, std::size_t begin,
                         std::size_t size) {
    return Batch3Points{p.x.subspan(begin, size), p.y.subspan(begin, size),
                        p.z.subspan(begin, size)};
  };
  const grpc::Status status =
      SolveInChunks(n, cancelled, [&](std::size_t begin, std::size_t size) {
        SolveTwoBone3Batch(
            limb, points(targets, begin, size), pole,
            per_target_poles ? points(poles, begin, size) : Batch3Points{},
            options,
            {output.outcome.subspan(begin, size),
             ChunkOf(output.elbow_x, begin, size),
             ChunkOf(output.elbow_y, begin, size),
             ChunkOf(output.elbow_z, begin, size),
             ChunkOf(output.end_x, begin, size),
             ChunkOf(output.end_y, begin, size),
             ChunkOf(output.end_z, begin, size),
             ChunkOf(output.elbow_angle_rad, begin, size),
             ChunkOf(output.miss_distance, begin, size),
             ChunkOf(output.stretch_factor, begin, size),
             ChunkOf(output.soften_distance, begin, size)});
      });
  return FinishBatch(status, outcomes, response, response->mutable_outcome(),
                     counts);
}

}  // namespace ik::server
