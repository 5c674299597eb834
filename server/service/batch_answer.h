// What the planar, spatial and joint-frame batch handlers share: the chunked
// solve loop that polls for cancellation, the chunks of the outputs a request
// asked for (proto/batch_answer_fields.h), and the outcome array with its
// counts or the empty answer of a failed batch.
#ifndef IK_SERVER_BATCH_ANSWER_H_
#define IK_SERVER_BATCH_ANSWER_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>

#include "google/protobuf/message.h"
#include "google/protobuf/repeated_field.h"
#include "grpcpp/support/status.h"
#include "ik/types.h"
#include "proto/batch_answer_fields.h"

namespace ik::server {

// Targets solved between two checks of `cancelled` in the batch handlers:
// small enough that a cancelled million-target batch stops within ~1 ms.
inline constexpr std::size_t kBatchChunk = 16384;

// Outcome counts of a batch, indexed by Outcome value.
using OutcomeCounts = std::array<std::uint64_t, kOutcomeSlots>;

// Runs solve_chunk(begin, size) for consecutive chunks of at most `chunk`
// (> 0) targets covering [0, n), polling `cancelled` (may be empty) before
// each. Returns OK, or CANCELLED ("batch cancelled after B of N targets") as
// soon as `cancelled` returns true.
grpc::Status SolveInChunks(
    std::size_t n, const std::function<bool()>& cancelled,
    const std::function<void(std::size_t begin, std::size_t size)>& solve_chunk,
    std::size_t chunk = kBatchChunk);

// The chunk [begin, begin + size) of an output; an empty output (not asked
// for) stays empty.
inline std::span<double> ChunkOf(std::span<double> values, std::size_t begin,
                                 std::size_t size) {
  return values.empty() ? values : values.subspan(begin, size);
}

// The end of a batch handler: when `solved` is OK, writes `outcomes` as the
// answer's outcome array (ik.v1.Outcome values; `outcome_field` null when
// the answer holds them already, as SolveJointsBatchResponse's chains do),
// adds each to `counts` and returns OK; otherwise clears `response` (a
// failed batch answers nothing) and returns `solved`.
grpc::Status FinishBatch(const grpc::Status& solved,
                         std::span<const Outcome> outcomes,
                         google::protobuf::Message* response,
                         google::protobuf::RepeatedField<int>* outcome_field,
                         OutcomeCounts* counts);

}  // namespace ik::server

#endif  // IK_SERVER_BATCH_ANSWER_H_
