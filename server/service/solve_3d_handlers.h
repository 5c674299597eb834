// The validate -> convert -> solve -> respond path of the spatial ik.v1
// methods (Solve3, Solve3Batch; Solve3Stream uses HandleSolve3 per message),
// independent of how the call arrived.
#ifndef IK_SERVER_SOLVE_3D_HANDLERS_H_
#define IK_SERVER_SOLVE_3D_HANDLERS_H_

#include <cstddef>
#include <functional>

#include "grpcpp/support/status.h"
#include "ik/v1/ik.pb.h"
#include "server/service/message_shapes.h"
#include "server/service/solve_handlers.h"

namespace ik::server {

// Validates `request` and, when valid, fills `response` with its answer.
// Returns OK or INVALID_ARGUMENT (response untouched).
grpc::Status HandleSolve3(const v1::Solve3Request& request,
                          v1::Solve3Response* response);

// Validates `request` (at most `limits.max_batch` targets) and solves it into
// `response` in request order, adding each target's outcome to `counts`.
// Only the arrays of request.answer_fields are filled (outcome always);
// stretch_factor only when the request enables stretch, soften_distance only
// when soften > 0. `cancelled` is polled every
// kBatchChunk targets; when it returns true the batch stops with CANCELLED.
// Returns OK, INVALID_ARGUMENT, RESOURCE_EXHAUSTED or CANCELLED.
grpc::Status HandleSolve3Batch(const v1::Solve3BatchRequest& request,
                               const BatchLimits& limits,
                               const std::function<bool()>& cancelled,
                               v1::Solve3BatchResponse* response,
                               OutcomeCounts* counts);

}  // namespace ik::server

#endif  // IK_SERVER_SOLVE_3D_HANDLERS_H_
