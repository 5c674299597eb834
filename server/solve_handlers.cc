// The per-method request path shared by the gRPC service and its tests.
#include "server/solve_handlers.h"

#include <algorithm>
#include <span>
#include <vector>

#include "ik/two_bone_solver.h"
#include "server/proto_convert.h"
#include "server/request_validation.h"

namespace ik::server {
namespace {

// The chunk [begin, begin + size) of an optional output; empty stays empty.
std::span<double> Chunk(std::span<double> values, std::size_t begin,
                        std::size_t size) {
  return values.empty() ? values : values.subspan(begin, size);
}

}  // namespace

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
                              std::size_t max_batch,
                              const std::function<bool()>& cancelled,
                              v1::SolveBatchResponse* response,
                              OutcomeCounts* counts) {
  if (grpc::Status status = ValidateSolveBatchRequest(request, max_batch);
      !status.ok()) {
    return status;
  }
  const std::size_t n = static_cast<std::size_t>(request.target_x_size());
  const Limb2 limb = ToDomain(request.limb());
  const SolveOptions options = ToSolveOptions(request);
  std::vector<Outcome> outcomes(n);
  // stretch_factor and soften_distance only when the request enables them.
  const BatchOutput output{
      outcomes,
      Packed(response->mutable_shoulder_angle(), n),
      Packed(response->mutable_elbow_angle(), n),
      Packed(response->mutable_miss_distance(), n),
      Packed(response->mutable_end_x(), n),
      Packed(response->mutable_end_y(), n),
      options.stretch.enabled ? Packed(response->mutable_stretch_factor(), n)
                              : std::span<double>(),
      options.soften > 0.0 ? Packed(response->mutable_soften_distance(), n)
                           : std::span<double>()};
  const std::span<const double> xs = View(request.target_x());
  const std::span<const double> ys = View(request.target_y());
  for (std::size_t begin = 0; begin < n; begin += kBatchChunk) {
    if (cancelled && cancelled()) {
      response->Clear();
      return grpc::Status(grpc::StatusCode::CANCELLED,
                          "batch cancelled after " + std::to_string(begin) +
                              " of " + std::to_string(n) + " targets");
    }
    const std::size_t size = std::min(kBatchChunk, n - begin);
    SolveTwoBoneBatch(
        limb, xs.subspan(begin, size), ys.subspan(begin, size), options,
        {output.outcome.subspan(begin, size),
         output.shoulder_angle_rad.subspan(begin, size),
         output.elbow_angle_rad.subspan(begin, size),
         output.miss_distance.subspan(begin, size),
         output.end_x.subspan(begin, size), output.end_y.subspan(begin, size),
         Chunk(output.stretch_factor, begin, size),
         Chunk(output.soften_distance, begin, size)});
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
