// The pieces the planar and spatial batch handlers share; see batch_answer.h.
#include "server/service/batch_answer.h"

#include <algorithm>
#include <string>

#include "ik/v1/ik.pb.h"
#include "server/service/proto_convert.h"

namespace ik::server {

grpc::Status SolveInChunks(
    std::size_t n, const std::function<bool()>& cancelled,
    const std::function<void(std::size_t begin, std::size_t size)>& solve_chunk,
    std::size_t chunk) {
  for (std::size_t begin = 0; begin < n; begin += chunk) {
    if (cancelled && cancelled()) {
      return grpc::Status(grpc::StatusCode::CANCELLED,
                          "batch cancelled after " + std::to_string(begin) +
                              " of " + std::to_string(n) + " targets");
    }
    solve_chunk(begin, std::min(chunk, n - begin));
  }
  return grpc::Status::OK;
}

grpc::Status FinishBatch(const grpc::Status& solved,
                         std::span<const Outcome> outcomes,
                         google::protobuf::Message* response,
                         google::protobuf::RepeatedField<int>* outcome_field,
                         OutcomeCounts* counts) {
  if (!solved.ok()) {
    response->Clear();
    return solved;
  }
  if (outcome_field != nullptr) {
    outcome_field->Resize(static_cast<int>(outcomes.size()),
                          v1::OUTCOME_UNSPECIFIED);
  }
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (outcome_field != nullptr) {
      outcome_field->Set(static_cast<int>(i), ToProto(outcomes[i]));
    }
    ++(*counts)[static_cast<std::size_t>(outcomes[i])];
  }
  return grpc::Status::OK;
}

}  // namespace ik::server
