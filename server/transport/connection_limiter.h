// Connection limits shared by every front end (gRPC, the HTTP/JSON gateway,
// /metrics): one vocabulary of caps, close reasons and metrics.
//
// Exported:
//   ik_connections{frontend}                   connections open now
//   ik_connections_closed_total{frontend,reason}
//       connections ikd refused or closed itself, by reason (a client that
//       hangs up is not counted here)
// frontend is "grpc", "http" or "metrics"; reason is one of CloseReasonLabel.
#ifndef IK_SERVER_CONNECTION_LIMITER_H_
#define IK_SERVER_CONNECTION_LIMITER_H_

#include <array>
#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

#include "prometheus/counter.h"
#include "prometheus/gauge.h"
#include "prometheus/registry.h"

namespace ik::server {

enum class Frontend { kGrpc, kHttp, kMetrics };
inline constexpr std::size_t kFrontendCount = 3;
// "grpc", "http", "metrics".
std::string_view FrontendLabel(Frontend frontend);

// Why ikd refused or closed a connection.
enum class CloseReason {
  kMaxConnections,           // over the total cap at accept
  kMaxConnectionsPerClient,  // over the per-client-address cap at accept
  kHandshakeTimeout,         // gRPC: no HTTP/2 preface and SETTINGS in time
  kHeaderTimeout,   // HTTP: request line and headers not complete in time
  kBodyTimeout,     // HTTP: request body not complete in time
  kIdleTimeout,     // HTTP: keep-alive connection idle too long
  kWriteTimeout,    // a client that does not read its answer in time
  kMemoryPressure,  // gRPC: shed while ikd's memory is over its bound
};
inline constexpr std::size_t kCloseReasonCount = 8;
// "max_connections", "max_connections_per_client", "handshake_timeout",
// "header_timeout", "body_timeout", "idle_timeout", "write_timeout",
// "memory_pressure".
std::string_view CloseReasonLabel(CloseReason reason);

// The connection families, with every (frontend, reason) child built once.
// Thread-safe; the registry must outlive it.
class ConnectionMetrics {
 public:
  explicit ConnectionMetrics(prometheus::Registry& registry);

  prometheus::Gauge& open(Frontend frontend) {
    return *open_[static_cast<std::size_t>(frontend)];
  }
  void RecordClosed(Frontend frontend, CloseReason reason) {
    closed_[static_cast<std::size_t>(frontend)]
           [static_cast<std::size_t>(reason)]
               ->Increment();
  }

 private:
  std::array<prometheus::Gauge*, kFrontendCount> open_{};
  std::array<std::array<prometheus::Counter*, kCloseReasonCount>,
             kFrontendCount>
      closed_{};
};

// Caps on open connections; 0 = no cap.
struct ConnectionLimits {
  std::size_t max_connections = 0;
  std::size_t max_connections_per_client = 0;
};

// Admission control for one front end: counts open connections in total and
// per client address, and keeps ik_connections{frontend} in step. A front
// end calls TryAdmit when it accepts a connection and Release exactly once
// for each admitted one when it is gone. Thread-safe.
class ConnectionLimiter {
 public:
  enum class Admission { kAdmitted, kOverTotal, kOverPerClient };

  // Borrows `metrics` (may be null: no metrics), which must outlive it.
  ConnectionLimiter(Frontend frontend, ConnectionLimits limits,
                    ConnectionMetrics* metrics);

  // `client_address` is the peer's IP address without the port ("127.0.0.2",
  // "::1"). A refusal is counted in ik_connections_closed_total with reason
  // max_connections or max_connections_per_client; the caller closes the
  // connection (or answers 503 where the protocol allows).
  Admission TryAdmit(std::string_view client_address);
  void Release(std::string_view client_address);

  std::size_t open_connections() const;
  std::size_t open_connections(std::string_view client_address) const;

 private:
  const Frontend frontend_;
  const ConnectionLimits limits_;
  ConnectionMetrics* const metrics_;
  mutable std::mutex mutex_;
  std::size_t open_ = 0;
  std::unordered_map<std::string, std::size_t> open_per_client_;
};

}  // namespace ik::server

#endif  // IK_SERVER_CONNECTION_LIMITER_H_
