// ikd's Prometheus metrics; see service_metrics.h.
#include "server/service/service_metrics.h"

#include <chrono>
#include <string>

#include "common/version.h"

namespace ik::server {
namespace {

constexpr std::array<Method, kMethodCount> kMethods = {
    Method::kSolve,
    Method::kSolveBatch,
    Method::kSolveStream,
    Method::kSolve3,
    Method::kSolve3Batch,
    Method::kSolve3Stream,
    Method::kSolveJoints,
    Method::kSolveJointsBatch,
    Method::kSolveJointsStream,
    Method::kHttpSolve,
    Method::kHttpSolveBatch,
    Method::kHttpSolve3,
    Method::kHttpSolve3Batch,
    Method::kHttpSolveJoints,
    Method::kHttpSolveJointsBatch};
// Every method once, in enum order (a missing one would be kSolve again).
static_assert(static_cast<std::size_t>(kMethods.back()) + 1 == kMethodCount);

constexpr std::array<Outcome, 6> kOutcomes = {
    Outcome::kReached,  Outcome::kReachedSingular, Outcome::kTooFar,
    Outcome::kTooClose, Outcome::kTargetAtRoot,    Outcome::kLimited};

// 10 us .. 1 s, about three buckets per decade.
const prometheus::Histogram::BucketBoundaries kDurationBuckets = {
    10e-6, 25e-6, 50e-6, 100e-6, 250e-6, 500e-6, 1e-3, 2.5e-3,
    5e-3,  10e-3, 25e-3, 50e-3,  0.1,    0.25,   0.5,  1.0};

const prometheus::Histogram::BucketBoundaries kBatchBuckets = {
    1, 10, 100, 1e3, 1e4, 1e5, 1e6};

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::string_view MethodLabel(Method method) {
  switch (method) {
    case Method::kSolve:
      return "solve";
    case Method::kSolveBatch:
      return "solve_batch";
    case Method::kSolveStream:
      return "solve_stream";
    case Method::kSolve3:
      return "solve3";
    case Method::kSolve3Batch:
      return "solve3_batch";
    case Method::kSolve3Stream:
      return "solve3_stream";
    case Method::kSolveJoints:
      return "solve_joints";
    case Method::kSolveJointsBatch:
      return "solve_joints_batch";
    case Method::kSolveJointsStream:
      return "solve_joints_stream";
    case Method::kHttpSolve:
      return "http_solve";
    case Method::kHttpSolveBatch:
      return "http_solve_batch";
    case Method::kHttpSolve3:
      return "http_solve3";
    case Method::kHttpSolve3Batch:
      return "http_solve3_batch";
    case Method::kHttpSolveJoints:
      return "http_solve_joints";
    case Method::kHttpSolveJointsBatch:
      return "http_solve_joints_batch";
  }
  return "unknown";
}

std::string_view CodeLabel(grpc::StatusCode code) {
  static constexpr std::array<std::string_view, 17> kNames = {
      "ok",
      "cancelled",
      "unknown",
      "invalid_argument",
      "deadline_exceeded",
      "not_found",
      "already_exists",
      "permission_denied",
      "resource_exhausted",
      "failed_precondition",
      "aborted",
      "out_of_range",
      "unimplemented",
      "internal",
      "unavailable",
      "data_loss",
      "unauthenticated"};
  const auto index = static_cast<std::size_t>(code);
  return index < kNames.size() ? kNames[index] : "unknown";
}

ServiceMetrics::ServiceMetrics(prometheus::Registry& registry) {
  auto& requests = prometheus::BuildCounter()
                       .Name("ik_rpc_requests_total")
                       .Help("RPCs answered, by method and gRPC status code.")
                       .Register(registry);
  auto& durations =
      prometheus::BuildHistogram()
          .Name("ik_rpc_duration_seconds")
          .Help("Time from the start of an RPC to its status, in seconds.")
          .Register(registry);
  auto& in_flight = prometheus::BuildGauge()
                        .Name("ik_rpc_in_flight")
                        .Help("RPCs being handled right now.")
                        .Register(registry);
  for (Method method : kMethods) {
    const auto m = static_cast<std::size_t>(method);
    const std::string label(MethodLabel(method));
    for (std::size_t code = 0; code < kCodeCount; ++code) {
      requests_[m][code] = &requests.Add(
          {{"method", label},
           {"code",
            std::string(CodeLabel(static_cast<grpc::StatusCode>(code)))}});
    }
    durations_[m] = &durations.Add({{"method", label}}, kDurationBuckets);
    in_flight_[m] = &in_flight.Add({{"method", label}});
  }
  auto& solves = prometheus::BuildCounter()
                     .Name("ik_solves_total")
                     .Help(
                         "Targets solved, by outcome; every batch target "
                         "counts.")
                     .Register(registry);
  for (Outcome outcome : kOutcomes) {
    solves_[static_cast<std::size_t>(outcome)] =
        &solves.Add({{"outcome", std::string(OutcomeName(outcome))}});
  }
  batch_targets_ = &prometheus::BuildHistogram()
                        .Name("ik_batch_targets")
                        .Help("Targets per SolveBatch call.")
                        .Register(registry)
                        .Add({}, kBatchBuckets);
  auto& stopped =
      prometheus::BuildCounter()
          .Name("ik_batches_stopped_total")
          .Help(
              "Batches stopped between chunks because their call ended, by "
              "gRPC status code (deadline_exceeded, cancelled).")
          .Register(registry);
  batches_stopped_deadline_ = &stopped.Add(
      {{"code", std::string(CodeLabel(grpc::StatusCode::DEADLINE_EXCEEDED))}});
  batches_stopped_cancelled_ = &stopped.Add(
      {{"code", std::string(CodeLabel(grpc::StatusCode::CANCELLED))}});
  // The "info" idiom: a constant 1 whose labels carry the facts, so queries
  // can join on it (e.g. which version each instance runs).
  prometheus::BuildGauge()
      .Name("ik_build_info")
      .Help("Always 1; the version label is the ikd release that serves.")
      .Register(registry)
      .Add({{"version", kVersion}})
      .Set(1);
}

void ServiceMetrics::RecordCall(Method method, grpc::StatusCode code,
                                double seconds) {
  const auto m = static_cast<std::size_t>(method);
  const auto c = static_cast<std::size_t>(code);
  requests_[m][c < kCodeCount
                   ? c
                   : static_cast<std::size_t>(grpc::StatusCode::UNKNOWN)]
      ->Increment();
  durations_[m]->Observe(seconds);
}

void ServiceMetrics::RecordSolves(Outcome outcome, std::uint64_t count) {
  solves_[static_cast<std::size_t>(outcome)]->Increment(
      static_cast<double>(count));
}

void ServiceMetrics::RecordSolves(
    const std::array<std::uint64_t, kOutcomeSlots>& counts) {
  for (Outcome outcome : kOutcomes) {
    const std::uint64_t n = counts[static_cast<std::size_t>(outcome)];
    if (n > 0) RecordSolves(outcome, n);
  }
}

void ServiceMetrics::RecordBatchSize(std::size_t targets) {
  batch_targets_->Observe(static_cast<double>(targets));
}

void ServiceMetrics::RecordBatchStopped(grpc::StatusCode code) {
  if (code == grpc::StatusCode::DEADLINE_EXCEEDED) {
    batches_stopped_deadline_->Increment();
  } else if (code == grpc::StatusCode::CANCELLED) {
    batches_stopped_cancelled_->Increment();
  }
}

CallRecorder::CallRecorder(ServiceMetrics& metrics, Method method)
    : metrics_(metrics), method_(method), start_ns_(NowNs()) {
  metrics_.calls_in_flight_.fetch_add(1, std::memory_order_acq_rel);
  metrics_.in_flight(method_).Increment();
}

void CallRecorder::Finish(grpc::StatusCode code) {
  metrics_.in_flight(method_).Decrement();
  metrics_.RecordCall(method_, code,
                      static_cast<double>(NowNs() - start_ns_) * 1e-9);
  metrics_.calls_in_flight_.fetch_sub(1, std::memory_order_acq_rel);
}

}  // namespace ik::server
