// Wires ikd together: the gRPC server (IkService, health, reflection), the
// batch worker pool and the Prometheus exposer. main() parses flags into
// ServerOptions and calls Start() and Shutdown().
#ifndef IK_SERVER_IKD_SERVER_H_
#define IK_SERVER_IKD_SERVER_H_

#include <cstddef>
#include <memory>
#include <string>

#include "grpcpp/grpcpp.h"

namespace ik::server {

struct ServerOptions {
  // gRPC listen address; port 0 picks a free port (see IkdServer::grpc_address).
  std::string listen = "127.0.0.1:50051";
  // Prometheus /metrics address; empty disables the endpoint.
  std::string metrics_listen = "127.0.0.1:9464";
  // Largest SolveBatch, in targets; also sizes the receive-message limit.
  std::size_t max_batch = 1'000'000;
  // Worker threads for large batches; 0 = one per core.
  std::size_t threads = 0;
  // Seconds in-flight calls get to finish at shutdown before being cancelled.
  double grace_period_seconds = 5.0;
};

// Bytes of a SolveBatch request with `max_batch` targets, plus headroom for
// the limb and framing: the receive-message limit ikd sets.
std::size_t MaxReceiveMessageBytes(std::size_t max_batch);

// Largest --max-batch whose message limit still fits gRPC's int sizes.
std::size_t MaxBatchLimit();

class IkdServer {
 public:
  // Starts serving. On failure (address in use, bad address, bad option)
  // returns a non-OK status naming the problem and leaves `server` empty.
  static grpc::Status Start(const ServerOptions& options,
                            std::unique_ptr<IkdServer>* server);
  ~IkdServer();

  // "host:port" actually bound (the port resolved when 0 was asked).
  const std::string& grpc_address() const { return grpc_address_; }
  // "host:port" of /metrics, or empty when disabled.
  const std::string& metrics_address() const { return metrics_address_; }

  // Graceful stop: health flips to NOT_SERVING, new calls get UNAVAILABLE,
  // calls in flight (and open streams) get up to the grace period, then gRPC
  // shuts down, cancelling what is left. Returns as soon as nothing is in
  // flight. Idempotent.
  void Shutdown();

 private:
  struct State;
  explicit IkdServer(std::unique_ptr<State> state);

  std::unique_ptr<State> state_;
  std::string grpc_address_;
  std::string metrics_address_;
};

}  // namespace ik::server

#endif  // IK_SERVER_IKD_SERVER_H_
