// The maths every gRPC peer in bench/ does per call: ikd's solver and proto
// conversions (the vectorised batch solve for SolveBatch, as ikd), with no
// validation, metrics or cancellation checks. Never give these bad requests:
// they reach the solver unchecked.
#ifndef IK_BENCH_PEER_MATHS_H_
#define IK_BENCH_PEER_MATHS_H_

#include <algorithm>
#include <cstddef>
#include <vector>

#include "ik/two_bone_solver.h"
#include "ik/v1/ik.pb.h"
#include "server/service/proto_convert.h"

namespace ik::bench {

inline void PeerSolve(const v1::SolveRequest& request,
                      v1::SolveResponse* response) {
  server::ToProto(SolveTwoBone(server::ToDomain(request.limb()),
                               server::ToDomain(request.target()),
                               server::ToSolveOptions(request)),
                  response);
}

// The five arrays and the outcomes ikd answers for a batch with stretch and
// soften off (the only kind the benchmarks send).
inline void PeerSolveBatch(const v1::SolveBatchRequest& request,
                           v1::SolveBatchResponse* response) {
  const auto n = static_cast<std::size_t>(
      std::min(request.target_x_size(), request.target_y_size()));
  std::vector<Outcome> outcomes(n);
  SolveTwoBoneBatch(
      server::ToDomain(request.limb()),
      server::View(request.target_x()).first(n),
      server::View(request.target_y()).first(n),
      server::ToSolveOptions(request),
      {outcomes, server::Packed(response->mutable_shoulder_angle(), n),
       server::Packed(response->mutable_elbow_angle(), n),
       server::Packed(response->mutable_miss_distance(), n),
       server::Packed(response->mutable_end_x(), n),
       server::Packed(response->mutable_end_y(), n)});
  auto* outcome_field = response->mutable_outcome();
  outcome_field->Resize(static_cast<int>(n), v1::OUTCOME_UNSPECIFIED);
  for (std::size_t i = 0; i < n; ++i) {
    outcome_field->Set(static_cast<int>(i), server::ToProto(outcomes[i]));
  }
}

}  // namespace ik::bench

#endif  // IK_BENCH_PEER_MATHS_H_
