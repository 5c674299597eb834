// The per-method request path shared by the gRPC service and its tests.
#include "server/service/solve_handlers.h"

#include <span>
#include <vector>

#include "ik/two_bone_solver.h"
#include "server/service/proto_convert.h"
#include "server/service/request_validation.h"

namespace ik::server {
grpc::Status HandleSolve(const v1::SolveRequest& request,
                         v1::SolveResponse* response) {
  if (grpc::Status status = ValidateSolveRequest(request); !status.ok()) {
    return status;
  }
  const Solution2 solution =
      SolveTwoBone(ToDomain(request.limb()), ToDomain(request.target()),
                   ToSolveOptions(request));
  ToProto(solution, response);
  return grpc::Status::OK;
}

grpc::Status HandleSolveBatch(const v1::SolveBatchRequest& request,
                              const BatchLimits& limits,
                              const std::function<bool()>& cancelled,
                              v1::SolveBatchResponse* response,
                              OutcomeCounts* counts) {
  if (grpc::Status status = ValidateSolveBatchRequest(request, limits);
      !status.ok()) {
    return status;
  }
  const std::size_t n = static_cast<std::size_t>(request.target_x_size());
  const Limb2 limb = ToDomain(request.limb());
  const SolveOptions options = ToSolveOptions(request);
  const BatchAnswerSelection asked = SelectBatchAnswer(request.answer_fields());
  const auto size_if = [n](bool wanted) { return wanted ? n : 0; };
  std::vector<Outcome> outcomes(n);
  const BatchOutput output{
      outcomes,
      Packed(response->mutable_shoulder_angle(), size_if(asked.angles)),
      Packed(response->mutable_elbow_angle(), size_if(asked.angles)),
      Packed(response->mutable_miss_distance(), size_if(asked.miss_distance)),
      Packed(response->mutable_end_x(), size_if(asked.end)),
      Packed(response->mutable_end_y(), size_if(asked.end)),
      Packed(response->mutable_stretch_factor(),
             size_if(asked.stretch_factor && options.stretch.enabled)),
      Packed(response->mutable_soften_distance(),
             size_if(asked.soften_distance && options.soften > 0.0))};
  const std::span<const double> xs = View(request.target_x());
  const std::span<const double> ys = View(request.target_y());
  const grpc::Status status =
      SolveInChunks(n, cancelled, [&](std::size_t begin, std::size_t size) {
        SolveTwoBoneBatch(limb, xs.subspan(begin, size),
                          ys.subspan(begin, size), options,
                          {output.outcome.subspan(begin, size),
                           ChunkOf(output.shoulder_angle_rad, begin, size),
                           ChunkOf(output.elbow_angle_rad, begin, size),
                           ChunkOf(output.miss_distance, begin, size),
                           ChunkOf(output.end_x, begin, size),
                           ChunkOf(output.end_y, begin, size),
                           ChunkOf(output.stretch_factor, begin, size),
                           ChunkOf(output.soften_distance, begin, size)});
      });
  return FinishBatch(status, outcomes, response, response->mutable_outcome(),
                     counts);
}

}  // namespace ik::server
