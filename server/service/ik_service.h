// ik.v1.IkService on gRPC's callback API: validate -> convert -> solve ->
// convert -> status, recording metrics for every call.
#ifndef IK_SERVER_IK_SERVICE_H_
#define IK_SERVER_IK_SERVICE_H_

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>

#include "grpcpp/grpcpp.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/service/answered_calls.h"
#include "server/service/call_tracker.h"
#include "server/service/message_shapes.h"
#include "server/service/service_metrics.h"
#include "server/service/worker_pool.h"

namespace ik::server {

class AnswerSampler;

// Batches with more targets than this run on the worker pool, so that long
// computations never hold gRPC's callback threads; smaller ones run inline.
inline constexpr std::size_t kInlineBatchLimit = 4096;

// Every method is raw (ByteBuffer in, ByteBuffer out) on the callback API,
// so that ikd parses requests itself: see server/service/wire_codec.h for why.
using IkServiceBase = v1::IkService::WithRawCallbackMethod_Solve<
    v1::IkService::WithRawCallbackMethod_SolveBatch<
        v1::IkService::WithRawCallbackMethod_SolveStream<
            v1::IkService::WithRawCallbackMethod_Solve3<
                v1::IkService::WithRawCallbackMethod_Solve3Batch<
                    v1::IkService::WithRawCallbackMethod_Solve3Stream<
                        v1::IkService::WithRawCallbackMethod_SolveJoints<
                            v1::IkService::
                                WithRawCallbackMethod_SolveJointsBatch<
                                    v1::IkService::
                                        WithRawCallbackMethod_SolveJointsStream<
                                            v1::IkService::Service>>>>>>>>>;

class IkService final : public IkServiceBase {
 public:
  struct Options {
    // Largest SolveBatch and Solve3Batch accepted, in targets (max_batch),
    // and SolveJointsBatch, in chains (the smaller of max_batch and
    // max_chains); larger ones get RESOURCE_EXHAUSTED naming the flag that
    // binds (before they are parsed).
    BatchLimits batch_limits;
    // Where every call's reactor is counted from the handler until gRPC is
    // done with the call (the drain of a graceful shutdown waits on it);
    // borrowed, must outlive the service. Null = not counted.
    CallTracker* calls = nullptr;
  };

  // Borrows `metrics`, `pool` and `sampler` (may be null: nothing is
  // sampled), which must outlive the service (and the server it is
  // registered with).
  IkService(const Options& options, ServiceMetrics& metrics, WorkerPool& pool,
            AnswerSampler* sampler);

  // Each parses its request bytes (INVALID_ARGUMENT when they do not parse),
  // then validates, solves and answers as ik.proto documents.
  grpc::ServerUnaryReactor* Solve(grpc::CallbackServerContext* context,
                                  const grpc::ByteBuffer* request,
                                  grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* SolveBatch(grpc::CallbackServerContext* context,
                                       const grpc::ByteBuffer* request,
                                       grpc::ByteBuffer* response) override;
  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* SolveStream(
      grpc::CallbackServerContext* context) override;

  // The spatial limb: same validation, metrics (methods "solve3",
  // "solve3_batch", "solve3_stream"), draining and worker-pool rules as
  // their planar twins. Not shadow-verified: the shadow verifier checks
  // planar answers only (ik-verify checks the spatial ones offline).
  grpc::ServerUnaryReactor* Solve3(grpc::CallbackServerContext* context,
                                   const grpc::ByteBuffer* request,
                                   grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* Solve3Batch(grpc::CallbackServerContext* context,
                                        const grpc::ByteBuffer* request,
                                        grpc::ByteBuffer* response) override;
  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* Solve3Stream(
      grpc::CallbackServerContext* context) override;

  // The joint-frame chain (methods "solve_joints", "solve_joints_batch",
  // "solve_joints_stream"): the same validation, metrics, draining and
  // worker-pool rules, a SolveJointsBatch's chains counted as targets. Not
  // shadow-verified either.
  grpc::ServerUnaryReactor* SolveJoints(grpc::CallbackServerContext* context,
                                        const grpc::ByteBuffer* request,
                                        grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* SolveJointsBatch(
      grpc::CallbackServerContext* context, const grpc::ByteBuffer* request,
      grpc::ByteBuffer* response) override;
  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>*
  SolveJointsStream(grpc::CallbackServerContext* context) override;

  // From now on new calls get UNAVAILABLE; calls already running (and open
  // streams) go on. Thread-safe.
  void StartDraining() { draining_.store(true, std::memory_order_release); }

 private:
  bool draining() const { return draining_.load(std::memory_order_acquire); }

  // The one implementation of each call shape; `handle` is the method's
  // handler (solve_handlers.h, solve_3d_handlers.h, solve_joints_handlers.h).
  // ServeBatch counts a request's targets with BatchTargets (ik_service.cc)
  // and on the wire as its table in message_shapes.h says.
  template <typename Request, typename Response>
  grpc::ServerUnaryReactor* ServeUnary(
      Method method, grpc::Status (*handle)(const Request&, Response*),
      grpc::CallbackServerContext* context, const grpc::ByteBuffer* request,
      grpc::ByteBuffer* response);
  template <typename Request, typename Response>
  grpc::ServerUnaryReactor* ServeBatch(
      Method method,
      grpc::Status (*handle)(const Request&, const BatchLimits&,
                             const std::function<bool()>&, Response*,
                             std::array<std::uint64_t, kOutcomeSlots>*),
      grpc::CallbackServerContext* context, const grpc::ByteBuffer* request,
      grpc::ByteBuffer* response);

  template <typename Request, typename Response>
  friend class StreamReactor;

  const Options options_;
  ServiceMetrics& metrics_;
  WorkerPool& pool_;
  const AnsweredCalls answered_;
  std::atomic<bool> draining_{false};
};

}  // namespace ik::server

#endif  // IK_SERVER_IK_SERVICE_H_
