// Wires ikd together: the gRPC server (IkService, health, reflection) and
// its listener, the batch worker pool, the shadow verifier, /metrics and the
// HTTP/JSON gateway. main() parses flags into ServerOptions
// (server/server_options.h) and calls Start() and Shutdown().
#ifndef IK_SERVER_IKD_SERVER_H_
#define IK_SERVER_IKD_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/server_options.h"
#include "server/transport/tls_credentials.h"

namespace ik::server {

class IkdServer {
 public:
  // Starts serving. On failure returns INVALID_ARGUMENT naming the flag
  // and value of a bad option (CheckServerLimits in server/server_limits.h,
  // TlsModeFor and MakeServerCredentials in server/transport/tls_credentials.h)
  // or UNAVAILABLE naming an address that is in use or invalid.
  static absl::StatusOr<std::unique_ptr<IkdServer>> Start(
      const ServerOptions& options);
  ~IkdServer();

  // "host:port" actually bound (the port resolved when 0 was asked).
  const std::string& grpc_address() const { return grpc_address_; }
  // "host:port" of /metrics, or empty when disabled.
  const std::string& metrics_address() const { return metrics_address_; }
  // "host:port" of the HTTP/JSON gateway, or empty when disabled.
  const std::string& http_address() const { return http_address_; }
  // Plaintext, TLS or mutual TLS (client certificates required).
  TlsMode tls_mode() const { return tls_mode_; }

  // Graceful stop: health (gRPC and /healthz) flips to NOT_SERVING, new
  // calls (gRPC and HTTP) get UNAVAILABLE,
  // calls in flight (and open streams) get up to the grace period. Once
  // nothing is in flight and no call has arrived for 100 ms (or at the grace
  // deadline) health watches end and gRPC shuts down, cancelling what is
  // left. Idempotent.
  void Shutdown();

 private:
  struct State;
  explicit IkdServer(std::unique_ptr<State> state);

  std::unique_ptr<State> state_;
  std::string grpc_address_;
  std::string metrics_address_;
  std::string http_address_;
  TlsMode tls_mode_ = TlsMode::kOff;
};

}  // namespace ik::server

#endif  // IK_SERVER_IKD_SERVER_H_
