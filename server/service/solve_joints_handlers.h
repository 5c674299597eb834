// The validate -> convert -> solve -> respond path of the joint-frame ik.v1
// methods (SolveJoints, SolveJointsBatch; SolveJointsStream uses
// HandleSolveJoints per message), independent of how the call arrived.
#ifndef IK_SERVER_SOLVE_JOINTS_HANDLERS_H_
#define IK_SERVER_SOLVE_JOINTS_HANDLERS_H_

#include <cstddef>
#include <functional>

#include "grpcpp/support/status.h"
#include "ik/v1/ik.pb.h"
#include "server/service/batch_answer.h"
#include "server/service/message_shapes.h"

namespace ik::server {

// Chains solved between two checks of `cancelled` in HandleSolveJointsBatch:
// a chain costs about as much as a few dozen batch targets, so a cancelled
// batch of --max-batch chains still stops within a few milliseconds.
inline constexpr std::size_t kJointsBatchChunk = 1024;

// Validates `request` and, when valid, fills `response` with its answer.
// Returns OK or INVALID_ARGUMENT (response untouched).
grpc::Status HandleSolveJoints(const v1::SolveJointsRequest& request,
                               v1::SolveJointsResponse* response);

// Validates `request` (at most min(`limits.max_batch`, `limits.max_chains`)
// chains; a bad chain is INVALID_ARGUMENT naming chains[i]) and answers every
// chain in request order, adding each chain's outcome to `counts`. `cancelled`
// is polled every kJointsBatchChunk chains; when it returns true the batch
// stops with CANCELLED and an empty response. Returns OK, INVALID_ARGUMENT,
// RESOURCE_EXHAUSTED or CANCELLED.
grpc::Status HandleSolveJointsBatch(const v1::SolveJointsBatchRequest& request,
                                    const BatchLimits& limits,
                                    const std::function<bool()>& cancelled,
                                    v1::SolveJointsBatchResponse* response,
                                    OutcomeCounts* counts);

}  // namespace ik::server

#endif  // IK_SERVER_SOLVE_JOINTS_HANDLERS_H_
