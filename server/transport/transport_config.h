// How ikd's gRPC connections behave: message sizes, streams per connection,
// the resource quota, keepalive, handshake, idle and age limits, as gRPC
// channel arguments on the server builder. Its own options (TransportOptions)
// rather than ikd's configuration, so the transport layer does not depend on
// ikd's wiring (ikd_server.cc fills them from ServerOptions).
#ifndef IK_SERVER_TRANSPORT_CONFIG_H_
#define IK_SERVER_TRANSPORT_CONFIG_H_

#include <climits>
#include <cstddef>
#include <cstdint>

#include "grpcpp/resource_quota.h"
#include "grpcpp/server_builder.h"

namespace ik::server {

// Largest time a millisecond channel argument can hold, in seconds; the
// limit checks (server/server_limits.h) refuse longer times.
inline constexpr double kMaxChannelArgSeconds = INT_MAX / 1000.0;

// `seconds` as a millisecond channel argument, rounded up and capped at
// INT_MAX; 0 becomes `zero_value` (gRPC's "off" for that argument).
int ChannelArgMilliseconds(double seconds, int zero_value);

// The transport limits, already checked (CheckServerLimits); times in
// seconds. The meaning of each is the ServerOptions field of the same name
// (server/server_options.h).
struct TransportOptions {
  // Largest message received and sent, in bytes (each at most INT_MAX).
  std::size_t max_receive_message_bytes = 0;
  std::size_t max_send_message_bytes = 0;
  std::uint32_t max_concurrent_streams = 100;
  // gRPC's resource quota in MiB; 0 = no quota.
  std::size_t max_memory_mb = 0;
  double keepalive_seconds = 30.0;
  double keepalive_timeout_seconds = 10.0;
  double handshake_timeout_seconds = 10.0;
  // 0 = no idle limit / no age limit.
  double max_connection_idle_seconds = 0.0;
  double max_connection_age_seconds = 0.0;
  // What a connection past its age still gets to finish its calls.
  double max_connection_age_grace_seconds = 0.0;
};

// Sets on `builder` every limit of `options`: message sizes,
// max_concurrent_streams, keepalive (pings also without calls; client pings
// closer than 10 s without data count as strikes, GOAWAY after 2), the
// handshake timeout, max idle and max age (with its grace), and refuses
// SO_REUSEPORT so that a taken port is an error. Sizes `quota` to
// max_memory_mb (unless 0) with a cap on sync-API threads and hands it to
// the builder; `quota` must outlive the server built.
void ConfigureTransport(const TransportOptions& options,
                        grpc::ResourceQuota* quota,
                        grpc::ServerBuilder* builder);

}  // namespace ik::server

#endif  // IK_SERVER_TRANSPORT_CONFIG_H_
