// ikd's configuration: what main() parses from the flags and
// IkdServer::Start() wires (server/ikd_server.h). Defaults here are the
// in-process defaults; ikd's flags override a few (see each field).
#ifndef IK_SERVER_SERVER_OPTIONS_H_
#define IK_SERVER_SERVER_OPTIONS_H_

#include <cstddef>
#include <cstdint>
#include <string>

#include "server/transport/http_server.h"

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
  // HTTP/JSON gateway and playground address (server/gateway/http_gateway.h);
  // empty disables it. Off here so that in-process servers never collide on a
  // fixed port; ikd's --http-listen defaults to 127.0.0.1:8080.
  std::string http_listen;
  // Deadlines and connection caps of the HTTP gateway's and /metrics' ports
  // (server/transport/http_server.h).
  HttpLimits http_limits = kDefaultHttpLimits;
  HttpLimits metrics_limits = kDefaultMetricsLimits;
  // Largest SolveBatch and Solve3Batch, in targets, and SolveJointsBatch, in
  // chains, unless max_chains is smaller; also sizes the message limits.
  std::size_t max_batch = 1'000'000;
  // Largest SolveJointsBatch, in chains (the smaller of this and max_batch
  // binds); also sizes the message limits for that method.
  std::size_t max_chains = 10'000;
  // Worker threads for large batches; 0 = one per core.
  std::size_t threads = 0;
  // Seconds in-flight calls get to finish at shutdown before being cancelled.
  double grace_period_seconds = 5.0;
  // Fraction in [0, 1] of answers re-checked by the Ceres verifier on a
  // background thread (ShadowVerifier); 0 = off.
  double verify_sample = 0.0;

  // Limits and hardening (docs/operations.md "Limits and hardening"). Times
  // in seconds; for the connection-level ones 0 turns the mechanism off.
  //
  // Calls (HTTP/2 streams) one client connection may have open at once;
  // gRPC clients queue further calls until one finishes.
  std::uint32_t max_concurrent_streams = 100;
  // Bytes gRPC may hold for connection and incoming-message buffers, in MiB
  // (gRPC's resource quota); 0 = no quota. Under pressure gRPC cancels
  // streams (RESOURCE_EXHAUSTED) and sends connections GOAWAY (UNAVAILABLE).
  // Must hold the largest request (MaxReceiveMessageBytes). With plaintext, ikd
  // also sheds the busiest gRPC connection while its resident memory is above
  // MemoryGuardBytes (server/server_limits.h; the guard is in
  // server/transport/grpc_listener.h).
  std::size_t max_memory_mb = 1024;
  // Ping a connection after this long without activity ...
  double keepalive_seconds = 30.0;
  // ... and close it if the ping is not answered within this.
  double keepalive_timeout_seconds = 10.0;
  // Plaintext gRPC connections open at once, in total and per client IP
  // address (server/transport/grpc_listener.h); further ones are closed at
  // accept (ik_connections_closed_total{frontend="grpc"}). 0 = no cap. ikd's
  // flag default for the total is DefaultMaxConnections
  // (server/transport/fd_limit.h). With TLS gRPC owns the listener and these do
  // not apply.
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
  // tls_client_ca additionally requires a client certificate signed by it
  // (TlsModeFor in server/transport/tls_credentials.h).
  std::string tls_cert;
  std::string tls_key;
  std::string tls_client_ca;
};

}  // namespace ik::server

#endif  // IK_SERVER_SERVER_OPTIONS_H_
