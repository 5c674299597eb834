// The joint-frame request path shared by the gRPC service, the gateway and
// their tests.
#include "server/service/solve_joints_handlers.h"

#include <vector>

#include "ik/two_bone_joints.h"
#include "server/service/proto_convert_joints.h"
#include "server/service/request_validation.h"

namespace ik::server {

grpc::Status HandleSolveJoints(const v1::SolveJointsRequest& request,
                               v1::SolveJointsResponse* response) {
  if (grpc::Status status = ValidateSolveJointsRequest(request); !status.ok()) {
    return status;
  }
  ToProto(SolveTwoBoneJoints(ToDomain(request)), response);
  return grpc::Status::OK;
}

grpc::Status HandleSolveJointsBatch(const v1::SolveJointsBatchRequest& request,
                                    const BatchLimits& limits,
                                    const std::function<bool()>& cancelled,
                                    v1::SolveJointsBatchResponse* response,
                                    OutcomeCounts* counts) {
  if (grpc::Status status = ValidateSolveJointsBatchRequest(request, limits);
      !status.ok()) {
    return status;
  }
  const int n = request.chains_size();
  response->mutable_chains()->Reserve(n);
  for (int i = 0; i < n; ++i) response->add_chains();
  std::vector<Outcome> outcomes(static_cast<std::size_t>(n));
  const grpc::Status status = SolveInChunks(
      outcomes.size(), cancelled,
      [&](std::size_t begin, std::size_t size) {
        for (std::size_t i = begin; i < begin + size; ++i) {
          const int index = static_cast<int>(i);
          const JointsSolution solution =
              SolveTwoBoneJoints(ToDomain(request.chains(index)));
          outcomes[i] = solution.outcome;
          ToProto(solution, response->mutable_chains(index));
        }
      },
      kJointsBatchChunk);
  return FinishBatch(status, outcomes, response, /*outcome_field=*/nullptr,
                     counts);
}

}  // namespace ik::server
