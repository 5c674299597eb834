// Wires ikd together: the gRPC server (IkService, health, reflection), the
// batch worker pool and the Prometheus exposer. main() parses flags into
// ServerOptions and calls Start() and Shutdown().
#ifndef IK_SERVER_IKD_SERVER_H_
#define IK_SERVER_IKD_SERVER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "grpcpp/grpcpp.h"
#include "server/http_server.h"

namespace ik::server {

// Deadlines and caps of the HTTP/JSON gateway's port (--http-* flags): room
// for browsers (6 connections each) and scripts behind one NAT address,
// while a few hundred connections stay far below the usual 1024 file
// descriptors.
inline constexpr HttpLimits kDefaultHttpLimits{
    .connections = {.max_connections = 256, .max_connections_per_client = 32},
    .header_timeout_seconds = 10.0,
    .body_timeout_seconds = 60.0,
    .idle_timeout_seconds = 15.0,
    .write_timeout_seconds = 60.0};
// The same for /metrics (--metrics-* flags): a scrape is one small GET from
// a few Prometheus servers, each keeping its connection between scrapes;
// the total leaves room for many idle connections from many addresses.
inline constexpr HttpLimits kDefaultMetricsLimits{
    .connections = {.max_connections = 128, .max_connections_per_client = 8},
    .header_timeout_seconds = 10.0,
    .body_timeout_seconds = 10.0,
    .idle_timeout_seconds = 120.0,
    .write_timeout_seconds = 30.0};

struct ServerOptions {
  // gRPC listen address; port 0 picks a free port (see
  // IkdServer::grpc_address).
  std::string listen = "127.0.0.1:50051";
  // Prometheus /metrics address; empty disables the endpoint.
  std::string metrics_listen = "127.0.0.1:9464";
  // HTTP/JSON gateway and playground address (server/http_gateway.h); empty
  // disables it. Off here so that in-process servers never collide on a
  // fixed port; ikd's --http-listen defaults to 127.0.0.1:8080.
  std::string http_listen;
  // Deadlines and connection caps of the HTTP gateway's and /metrics' ports
  // (server/http_server.h).
  HttpLimits http_limits = kDefaultHttpLimits;
  HttpLimits metrics_limits = kDefaultMetricsLimits;
  // Largest SolveBatch, in targets; also sizes both message limits.
  std::size_t max_batch = 1'000'000;
  // Worker threads for large batches; 0 = one per core.
  std::size_t threads = 0;
  // Seconds in-flight calls get to finish at shutdown before being cancelled.
  double grace_period_seconds = 5.0;
  // Fraction in [0, 1] of answers re-checked by the Ceres verifier on a
  // background thread (ShadowVerifier); 0 = off.
  double verify_sample = 0.0;

  // Limits and hardening (README "Limits and hardening"). Times in seconds;
  // for the connection-level ones 0 turns the mechanism off.
  //
  // Calls (HTTP/2 streams) one client connection may have open at once;
  // gRPC clients queue further calls until one finishes.
  std::uint32_t max_concurrent_streams = 100;
  // Bytes gRPC may hold for connection and incoming-message buffers, in MiB
  // (gRPC's resource quota); 0 = no quota. Under pressure gRPC cancels
  // streams (RESOURCE_EXHAUSTED) and sends connections GOAWAY (UNAVAILABLE).
  // Must hold one max_batch request. With plaintext, ikd also sheds the
  // busiest gRPC connection while its resident memory is above
  // MemoryGuardBytes (server/grpc_listener.h, memory guard).
  std::size_t max_memory_mb = 1024;
  // Ping a connection after this long without activity ...
  double keepalive_seconds = 30.0;
  // ... and close it if the ping is not answered within this.
  double keepalive_timeout_seconds = 10.0;
  // Plaintext gRPC connections open at once, in total and per client IP
  // address (server/grpc_listener.h); further ones are closed at accept
  // (ik_connections_closed_total{frontend="grpc"}). 0 = no cap. ikd's flag
  // default for the total is DefaultMaxConnections (server/fd_limit.h). With
  // TLS gRPC owns the listener and these do not apply.
  std::size_t max_connections = 0;
  std::size_t max_connections_per_client = 256;
  // A connection must complete its handshake within this: the HTTP/2 preface
  // and first frame header (plaintext), or TLS and HTTP/2 (TLS).
  double handshake_timeout_seconds = 10.0;
  // Close (GOAWAY) a connection that has had no call for this long.
  double max_connection_idle_seconds = 300.0;
  // Close (GOAWAY) every connection after this long, then cancel what is
  // still open on it after grace_period_seconds more.
  double max_connection_age_seconds = 0.0;

  // TLS: PEM files. tls_cert + tls_key serve TLS instead of plaintext;
  // tls_client_ca additionally requires a client certificate signed by it.
  std::string tls_cert;
  std::string tls_key;
  std::string tls_client_ca;
};

// What ikd's resident memory may exceed --max-memory-mb by before the memory
// guard sheds connections, in MiB, besides the worker pool's batches: ikd's
// code, stacks, metrics and allocator slack.
inline constexpr std::size_t kMemoryGuardAllowanceMb = 32;

// Sanitizer builds keep shadow memory, quarantined blocks and fake stacks
// that count in RSS but are not ikd's data (ASan's quarantine alone holds
// 16-256 MiB); the guard leaves them this much more, in MiB, so that it
// sheds no client for memory the sanitizer holds.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr std::size_t kMemoryGuardSanitizerAllowanceMb = 512;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr std::size_t kMemoryGuardSanitizerAllowanceMb = 512;
#else
inline constexpr std::size_t kMemoryGuardSanitizerAllowanceMb = 0;
#endif
#else
inline constexpr std::size_t kMemoryGuardSanitizerAllowanceMb = 0;
#endif

// The memory guard's bound in bytes: --max-memory-mb (gRPC's quota), plus
// kMemoryGuardAllowanceMb (and kMemoryGuardSanitizerAllowanceMb), plus the
// largest batches the worker pool may hold
// legitimately (`threads` workers, each running one and queueing
// kQueuedBatchesPerWorker, each a max_batch request and answer). 0 when
// max_memory_mb is 0 (no quota, no guard).
std::size_t MemoryGuardBytes(std::size_t max_memory_mb, std::size_t max_batch,
                             std::size_t threads);

// Bytes of a SolveBatch request with `max_batch` targets, plus headroom for
// the limb and framing: the receive-message limit ikd sets.
std::size_t MaxReceiveMessageBytes(std::size_t max_batch);

// Bytes of a SolveBatch response with `max_batch` targets (five doubles and
// one outcome varint each), plus headroom: the send-message limit ikd sets.
std::size_t MaxSendMessageBytes(std::size_t max_batch);

// Largest --max-batch whose message limits still fit gRPC's int sizes.
std::size_t MaxBatchLimit();

// Largest --max-memory-mb whose byte count fits a size_t.
std::size_t MaxMemoryMbLimit();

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
  // "host:port" of the HTTP/JSON gateway, or empty when disabled.
  const std::string& http_address() const { return http_address_; }
  // "off", "tls" or "mtls" (client certificates required).
  const std::string& transport_security() const { return security_; }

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
  std::string security_;
};

}  // namespace ik::server

#endif  // IK_SERVER_IKD_SERVER_H_
