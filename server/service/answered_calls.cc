#include "server/service/answered_calls.h"

#include <algorithm>
#include <cstddef>

#include "server/service/answer_sampler.h"

namespace ik::server {

void AnsweredCalls::Record(const v1::SolveRequest& request,
                           const v1::SolveResponse& response) const {
  metrics_.RecordSolves(static_cast<Outcome>(response.outcome()));
  if (sampler_ != nullptr) sampler_->MaybeVerify(request, response);
}

void AnsweredCalls::Record(const v1::Solve3Request& request,
                           const v1::Solve3Response& response) const {
  metrics_.RecordSolves(static_cast<Outcome>(response.outcome()));
  if (sampler_ != nullptr) sampler_->MaybeVerify(request, response);
}

void AnsweredCalls::RecordBatch(const v1::SolveBatchRequest& request,
                                const v1::SolveBatchResponse& response,
                                const OutcomeCounts& counts) const {
  metrics_.RecordSolves(counts);
  metrics_.RecordBatchSize(static_cast<std::size_t>(request.target_x_size()));
  if (sampler_ != nullptr) sampler_->MaybeVerifyBatch(request, response);
}

void AnsweredCalls::RecordBatch(const v1::Solve3BatchRequest& request,
                                const v1::Solve3BatchResponse& /*response*/,
                                const OutcomeCounts& counts) const {
  metrics_.RecordSolves(counts);
  metrics_.RecordBatchSize(static_cast<std::size_t>(request.target_x_size()));
}

void AnsweredCalls::Record(const v1::SolveJointsRequest& request,
                           const v1::SolveJointsResponse& response) const {
  metrics_.RecordSolves(static_cast<Outcome>(response.outcome()));
  if (sampler_ != nullptr) sampler_->MaybeVerify(request, response);
}

void AnsweredCalls::RecordBatch(const v1::SolveJointsBatchRequest& request,
                                const v1::SolveJointsBatchResponse& response,
                                const OutcomeCounts& counts) const {
  metrics_.RecordSolves(counts);
  metrics_.RecordBatchSize(static_cast<std::size_t>(request.chains_size()));
  if (sampler_ == nullptr) return;
  const int n = std::min(request.chains_size(), response.chains_size());
  for (int i = 0; i < n; ++i) {
    sampler_->MaybeVerify(request.chains(i), response.chains(i));
  }
}

}  // namespace ik::server
