// Where the service hands answers it has sent for a second look: the shadow
// verifier (server/shadow/shadow_verifier.h) implements it and ikd's wiring
// (server/ikd_server.cc) injects it, so the service layer links neither the
// verifier nor Ceres.
#ifndef IK_SERVER_ANSWER_SAMPLER_H_
#define IK_SERVER_ANSWER_SAMPLER_H_

#include "ik/v1/ik.pb.h"

namespace ik::server {

// Called on the request path after the answer was sent successfully (valid
// request, status OK), from any thread at once: implementations must be
// thread-safe and must not block (sample, copy what they need, return).
class AnswerSampler {
 public:
  virtual ~AnswerSampler() = default;
  // One answer of Solve or SolveStream.
  virtual void MaybeVerify(const v1::SolveRequest& request,
                           const v1::SolveResponse& response) = 0;
  // A SolveBatch answer, as its handler filled it (answer_fields included).
  virtual void MaybeVerifyBatch(const v1::SolveBatchRequest& request,
                                const v1::SolveBatchResponse& response) = 0;
  // One answer of Solve3 or Solve3Stream.
  virtual void MaybeVerify(const v1::Solve3Request& request,
                           const v1::Solve3Response& response) = 0;
  // One answer of SolveJoints or SolveJointsStream, or one chain of a
  // SolveJointsBatch.
  virtual void MaybeVerify(const v1::SolveJointsRequest& request,
                           const v1::SolveJointsResponse& response) = 0;
};

}  // namespace ik::server

#endif  // IK_SERVER_ANSWER_SAMPLER_H_
