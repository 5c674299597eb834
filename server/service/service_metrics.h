// The Prometheus metrics ikd exports, built once and kept as references.
//
// prometheus-cpp's Family::Add is slow and takes a lock, so every child the
// request path touches (one per method x status code, per outcome) is
// created in the constructor; recording is then a lookup in a fixed array.
//
// Exported (all lower-case label values):
//   ik_rpc_requests_total{method,code}   calls answered, by gRPC status code
//   ik_rpc_duration_seconds{method}      histogram, 10 us .. 1 s buckets
//   ik_rpc_in_flight{method}             calls being handled
//   ik_solves_total{outcome}             targets solved (each batch target)
//   ik_batch_targets                     histogram of SolveBatch and
//                                        Solve3Batch sizes (targets) and
//                                        SolveJointsBatch sizes (chains)
//   ik_batches_stopped_total{code}       batches stopped between chunks
//                                        because their call ended
//                                        (deadline_exceeded, cancelled)
//   ik_build_info{version}               1; version = ikd's release
#ifndef IK_SERVER_SERVICE_METRICS_H_
#define IK_SERVER_SERVICE_METRICS_H_

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "grpcpp/support/status.h"
#include "ik/types.h"
#include "prometheus/counter.h"
#include "prometheus/gauge.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"

namespace ik::server {

// The RPC methods, as they appear in the `method` label (MethodLabel: the
// API's method in snake case, "solve3_batch"). The kHttp* ones are the
// HTTP/JSON gateway's routes (server/gateway/http_gateway.h), labelled
// "http_" and the gRPC method's label ("http_solve3_batch"): "http" is the
// gateway's name in every metric, as in ik_connections{frontend="http"}.
enum class Method {
  kSolve,
  kSolveBatch,
  kSolveStream,
  kSolve3,
  kSolve3Batch,
  kSolve3Stream,
  kSolveJoints,
  kSolveJointsBatch,
  kSolveJointsStream,
  kHttpSolve,
  kHttpSolveBatch,
  kHttpSolve3,
  kHttpSolve3Batch,
  kHttpSolveJoints,
  kHttpSolveJointsBatch,
};
inline constexpr std::size_t kMethodCount = 15;
std::string_view MethodLabel(Method method);

// Lower-case name of a gRPC status code ("ok", "invalid_argument", ...).
std::string_view CodeLabel(grpc::StatusCode code);

// Thread-safe; the registry must outlive it.
class ServiceMetrics {
 public:
  explicit ServiceMetrics(prometheus::Registry& registry);

  // One finished call: its status and wall time in seconds.
  void RecordCall(Method method, grpc::StatusCode code, double seconds);
  // `count` targets solved with `outcome`.
  void RecordSolves(Outcome outcome, std::uint64_t count = 1);
  // Outcome counts indexed by Outcome value (see kOutcomeSlots).
  void RecordSolves(const std::array<std::uint64_t, kOutcomeSlots>& counts);
  void RecordBatchSize(std::size_t targets);
  // A batch that stopped between chunks because its call ended: `code` is
  // DEADLINE_EXCEEDED or CANCELLED (anything else is ignored).
  void RecordBatchStopped(grpc::StatusCode code);
  prometheus::Gauge& in_flight(Method method) {
    return *in_flight_[static_cast<std::size_t>(method)];
  }
  // Calls started and not yet recorded, over all methods (for draining).
  std::int64_t calls_in_flight() const {
    return calls_in_flight_.load(std::memory_order_acquire);
  }

 private:
  // gRPC codes run from OK (0) to UNAUTHENTICATED (16).
  static constexpr std::size_t kCodeCount = 17;

  std::array<std::array<prometheus::Counter*, kCodeCount>, kMethodCount>
      requests_{};
  std::array<prometheus::Histogram*, kMethodCount> durations_{};
  std::array<prometheus::Gauge*, kMethodCount> in_flight_{};
  std::array<prometheus::Counter*, kOutcomeSlots> solves_{};
  prometheus::Histogram* batch_targets_ = nullptr;
  prometheus::Counter* batches_stopped_deadline_ = nullptr;
  prometheus::Counter* batches_stopped_cancelled_ = nullptr;
  std::atomic<std::int64_t> calls_in_flight_{0};

  friend class CallRecorder;
};

// Counts a call in flight for its lifetime and records it when done.
class CallRecorder {
 public:
  CallRecorder(ServiceMetrics& metrics, Method method);
  ~CallRecorder() = default;
  CallRecorder(const CallRecorder&) = delete;
  CallRecorder& operator=(const CallRecorder&) = delete;
  // Records the call's status and duration; call exactly once.
  void Finish(grpc::StatusCode code);

 private:
  ServiceMetrics& metrics_;
  Method method_;
  std::int64_t start_ns_;
};

}  // namespace ik::server

#endif  // IK_SERVER_SERVICE_METRICS_H_
