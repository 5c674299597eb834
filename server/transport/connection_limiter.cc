// Connection caps and metrics shared by the front ends; see
// connection_limiter.h.
#include "server/transport/connection_limiter.h"

#include "prometheus/family.h"

namespace ik::server {
namespace {

constexpr std::array<Frontend, kFrontendCount> kFrontends = {
    Frontend::kGrpc, Frontend::kHttp, Frontend::kMetrics};
static_assert(static_cast<std::size_t>(kFrontends.back()) + 1 ==
              kFrontendCount);

constexpr std::array<CloseReason, kCloseReasonCount> kCloseReasons = {
    CloseReason::kMaxConnections,   CloseReason::kMaxConnectionsPerClient,
    CloseReason::kHandshakeTimeout, CloseReason::kHeaderTimeout,
    CloseReason::kBodyTimeout,      CloseReason::kIdleTimeout,
    CloseReason::kWriteTimeout,     CloseReason::kMemoryPressure};
static_assert(static_cast<std::size_t>(kCloseReasons.back()) + 1 ==
              kCloseReasonCount);

}  // namespace

std::string_view FrontendLabel(Frontend frontend) {
  switch (frontend) {
    case Frontend::kGrpc:
      return "grpc";
    case Frontend::kHttp:
      return "http";
    case Frontend::kMetrics:
      return "metrics";
  }
  return "unknown";
}

std::string_view CloseReasonLabel(CloseReason reason) {
  switch (reason) {
    case CloseReason::kMaxConnections:
      return "max_connections";
    case CloseReason::kMaxConnectionsPerClient:
      return "max_connections_per_client";
    case CloseReason::kHandshakeTimeout:
      return "handshake_timeout";
    case CloseReason::kHeaderTimeout:
      return "header_timeout";
    case CloseReason::kBodyTimeout:
      return "body_timeout";
    case CloseReason::kIdleTimeout:
      return "idle_timeout";
    case CloseReason::kWriteTimeout:
      return "write_timeout";
    case CloseReason::kMemoryPressure:
      return "memory_pressure";
  }
  return "unknown";
}

ConnectionMetrics::ConnectionMetrics(prometheus::Registry& registry) {
  auto& open = prometheus::BuildGauge()
                   .Name("ik_connections")
                   .Help("Client connections open, by front end.")
                   .Register(registry);
  auto& closed = prometheus::BuildCounter()
                     .Name("ik_connections_closed_total")
                     .Help(
                         "Connections ikd refused or closed itself (caps and "
                         "deadlines), by front end and reason.")
                     .Register(registry);
  for (Frontend frontend : kFrontends) {
    const std::string frontend_label(FrontendLabel(frontend));
    const auto f = static_cast<std::size_t>(frontend);
    open_[f] = &open.Add({{"frontend", frontend_label}});
    for (CloseReason reason : kCloseReasons) {
      closed_[f][static_cast<std::size_t>(reason)] =
          &closed.Add({{"frontend", frontend_label},
                       {"reason", std::string(CloseReasonLabel(reason))}});
    }
  }
}

ConnectionLimiter::ConnectionLimiter(Frontend frontend, ConnectionLimits limits,
                                     ConnectionMetrics* metrics)
    : frontend_(frontend), limits_(limits), metrics_(metrics) {}

ConnectionLimiter::Admission ConnectionLimiter::TryAdmit(
    std::string_view client_address) {
  Admission admission = Admission::kAdmitted;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (limits_.max_connections != 0 && open_ >= limits_.max_connections) {
      admission = Admission::kOverTotal;
    } else {
      std::size_t& for_client = open_per_client_[std::string(client_address)];
      if (limits_.max_connections_per_client != 0 &&
          for_client >= limits_.max_connections_per_client) {
        admission = Admission::kOverPerClient;
      } else {
        ++for_client;
        ++open_;
      }
    }
  }
  if (metrics_ != nullptr) {
    switch (admission) {
      case Admission::kAdmitted:
        metrics_->open(frontend_).Increment();
        break;
      case Admission::kOverTotal:
        metrics_->RecordClosed(frontend_, CloseReason::kMaxConnections);
        break;
      case Admission::kOverPerClient:
        metrics_->RecordClosed(frontend_,
                               CloseReason::kMaxConnectionsPerClient);
        break;
    }
  }
  return admission;
}

void ConnectionLimiter::Release(std::string_view client_address) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = open_per_client_.find(std::string(client_address));
    if (it == open_per_client_.end() || open_ == 0) return;  // not admitted
    --open_;
    if (--it->second == 0) open_per_client_.erase(it);
  }
  if (metrics_ != nullptr) metrics_->open(frontend_).Decrement();
}

std::size_t ConnectionLimiter::open_connections() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return open_;
}

std::size_t ConnectionLimiter::open_connections(
    std::string_view client_address) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = open_per_client_.find(std::string(client_address));
  return it == open_per_client_.end() ? 0 : it->second;
}

}  // namespace ik::server
