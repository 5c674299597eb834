// ikd's Prometheus endpoint: GET /metrics in the text exposition format
// (prometheus-cpp's registry and TextSerializer), served by ikd's
// event-driven HTTP server (server/transport/http_server.h) with its deadlines
// and connection caps. Every other path is 404, another method on /metrics 405.
#ifndef IK_SERVER_METRICS_ENDPOINT_H_
#define IK_SERVER_METRICS_ENDPOINT_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "prometheus/registry.h"
#include "server/transport/connection_limiter.h"
#include "server/transport/http_server.h"

namespace ik::server {

class MetricsEndpoint {
 public:
  struct Options {
    // "host:port"; port 0 picks a free port (see address()).
    std::string listen;
    // Deadlines and connection caps of the port (--metrics-* flags).
    HttpLimits limits;
  };

  // Starts listening. Borrows `registry` and `connections` (may be null),
  // which must outlive the endpoint. On failure (address in use or invalid)
  // returns UNAVAILABLE "cannot serve metrics on <listen>: <reason>".
  static absl::StatusOr<std::unique_ptr<MetricsEndpoint>> Start(
      const Options& options, prometheus::Registry& registry,
      ConnectionMetrics* connections);

  // "host:port" actually bound.
  const std::string& address() const { return server_->address(); }
  // Closes the listener and every connection. Idempotent.
  void Stop() { server_->Stop(); }

 private:
  MetricsEndpoint() = default;
  std::unique_ptr<HttpServer> server_;
};

}  // namespace ik::server

#endif  // IK_SERVER_METRICS_ENDPOINT_H_
