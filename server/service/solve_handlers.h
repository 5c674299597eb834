// The validate -> convert -> solve -> respond path of each ik.v1 method,
// independent of how the call arrived (gRPC reactor, fuzzer, tests).
#ifndef IK_SERVER_SOLVE_HANDLERS_H_
#define IK_SERVER_SOLVE_HANDLERS_H_

#include <cstddef>
#include <functional>

#include "grpcpp/support/status.h"
#include "ik/v1/ik.pb.h"
#include "server/service/batch_answer.h"
#include "server/service/message_shapes.h"

namespace ik::server {

// Validates `request` and, when valid, fills `response` with its answer.
// Returns OK or INVALID_ARGUMENT (response untouched).
grpc::Status HandleSolve(const v1::SolveRequest& request,
                         v1::SolveResponse* response);

// Validates `request` (at most `limits.max_batch` targets) and solves it into
// `response` in request order, adding each target's outcome to `counts`.
// Only the arrays of request.answer_fields are filled (and computed, where
// the work is separate); outcome always is. `cancelled` is polled between
// chunks; when it returns true the batch stops
// and CANCELLED is returned. Returns OK, INVALID_ARGUMENT, RESOURCE_EXHAUSTED
// or CANCELLED.
grpc::Status HandleSolveBatch(const v1::SolveBatchRequest& request,
                              const BatchLimits& limits,
                              const std::function<bool()>& cancelled,
                              v1::SolveBatchResponse* response,
                              OutcomeCounts* counts);

}  // namespace ik::server

#endif  // IK_SERVER_SOLVE_HANDLERS_H_
