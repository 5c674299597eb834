// How ikd's gRPC connections behave: message sizes, streams per connection,
// the resource quota, keepalive, handshake, idle and age limits, as gRPC
// channel arguments on the server builder, all derived from ServerOptions.
#ifndef IK_SERVER_TRANSPORT_CONFIG_H_
#define IK_SERVER_TRANSPORT_CONFIG_H_

#include <climits>

#include "grpcpp/resource_quota.h"
#include "grpcpp/server_builder.h"
#include "server/server_options.h"

namespace ik::server {

// Largest time a millisecond channel argument can hold, in seconds; the
// limit checks (server/server_limits.h) refuse longer times.
inline constexpr double kMaxChannelArgSeconds = INT_MAX / 1000.0;

// `seconds` as a millisecond channel argument, rounded up and capped at
// INT_MAX; 0 becomes `zero_value` (gRPC's "off" for that argument).
int ChannelArgMilliseconds(double seconds, int zero_value);

// Sets on `builder` every transport limit of `options` (already checked by
// CheckServerLimits): message sizes from max_batch, max_concurrent_streams,
// keepalive (pings also without calls; client pings closer than 10 s
// without data count as strikes, GOAWAY after 2), the handshake timeout,
// max idle and max age (with grace_period_seconds as the age grace), and
// refuses SO_REUSEPORT so that a taken port is an error. Sizes `quota` to
// max_memory_mb (unless 0) with a cap on sync-API threads and hands it to
// the builder; `quota` must outlive the server built.
void ConfigureTransport(const ServerOptions& options,
                        grpc::ResourceQuota* quota,
                        grpc::ServerBuilder* builder);

}  // namespace ik::server

#endif  // IK_SERVER_TRANSPORT_CONFIG_H_
