// What every front end of the service (gRPC in ik_service.h, HTTP/JSON in
// http_gateway.h) records after it has answered a call successfully, so
// that both count and sample alike.
#ifndef IK_SERVER_ANSWERED_CALLS_H_
#define IK_SERVER_ANSWERED_CALLS_H_

#include "ik/v1/ik.pb.h"
#include "server/service/service_metrics.h"
#include "server/service/solve_handlers.h"

namespace ik::server {

class AnswerSampler;

// Borrows `metrics` and `sampler` (may be null: nothing is sampled), which
// must outlive it. Thread-safe (both are).
class AnsweredCalls {
 public:
  AnsweredCalls(ServiceMetrics& metrics, AnswerSampler* sampler)
      : metrics_(metrics), sampler_(sampler) {}

  // The answer's outcome; the answer is also offered to the sampler.
  void Record(const v1::SolveRequest& request,
              const v1::SolveResponse& response) const;
  void Record(const v1::Solve3Request& request,
              const v1::Solve3Response& response) const;
  void Record(const v1::SolveJointsRequest& request,
              const v1::SolveJointsResponse& response) const;
  // A batch's outcome `counts` (as its handler returned them) and size; a
  // planar batch is also offered to the sampler, a SolveJointsBatch chain by
  // chain.
  void RecordBatch(const v1::SolveBatchRequest& request,
                   const v1::SolveBatchResponse& response,
                   const OutcomeCounts& counts) const;
  void RecordBatch(const v1::Solve3BatchRequest& request,
                   const v1::Solve3BatchResponse& response,
                   const OutcomeCounts& counts) const;
  // A SolveJointsBatch's size is its number of chains.
  void RecordBatch(const v1::SolveJointsBatchRequest& request,
                   const v1::SolveJointsBatchResponse& response,
                   const OutcomeCounts& counts) const;

 private:
  ServiceMetrics& metrics_;
  AnswerSampler* const sampler_;
};

}  // namespace ik::server

#endif  // IK_SERVER_ANSWERED_CALLS_H_
