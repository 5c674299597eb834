// gRPC channel arguments and resource quota from TransportOptions; see
// transport_config.h.
#include "server/transport/transport_config.h"

#include <algorithm>
#include <cmath>

namespace ik::server {
namespace {

// Only the sync-API service (reflection) draws threads from the resource
// quota; the callback services run on gRPC's own event-engine threads.
constexpr int kMaxSyncThreads = 8;
// Client pings closer together than this while ikd sends nothing count as
// strikes; past kMaxPingStrikes the connection gets GOAWAY too_many_pings.
constexpr int kMinClientPingIntervalMs = 10'000;
constexpr int kMaxPingStrikes = 2;

}  // namespace

int ChannelArgMilliseconds(double seconds, int zero_value) {
  if (seconds == 0.0) return zero_value;
  return static_cast<int>(
      std::min<double>(std::ceil(seconds * 1000.0), INT_MAX));
}

void ConfigureTransport(const TransportOptions& options,
                        grpc::ResourceQuota* quota,
                        grpc::ServerBuilder* builder) {
  // gRPC sets SO_REUSEPORT by default, which would let a second ikd bind the
  // same port and silently split the traffic; a taken port must be an error.
  builder->AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder->SetMaxReceiveMessageSize(
      static_cast<int>(options.max_receive_message_bytes));
  // gRPC's default send limit is unlimited; a bound sized for the largest
  // valid answer turns a bug into RESOURCE_EXHAUSTED instead of a huge write.
  builder->SetMaxSendMessageSize(
      static_cast<int>(options.max_send_message_bytes));
  builder->AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS,
                              static_cast<int>(options.max_concurrent_streams));
  if (options.max_memory_mb > 0) {
    quota->Resize(options.max_memory_mb << 20);
  }
  quota->SetMaxThreads(kMaxSyncThreads);
  builder->SetResourceQuota(*quota);
  // Keepalive: ping every connection (with or without calls) after
  // --keepalive-seconds of silence, and drop it when the ping goes
  // unanswered, so a vanished client's streams do not stay open. Pings
  // without data are not limited in number, so an idle stream is probed for
  // as long as it lasts (1.51 already exempts keepalive pings from the
  // default limit of two; this keeps it so).
  builder->AddChannelArgument(
      GRPC_ARG_KEEPALIVE_TIME_MS,
      ChannelArgMilliseconds(options.keepalive_seconds, INT_MAX));
  builder->AddChannelArgument(
      GRPC_ARG_KEEPALIVE_TIMEOUT_MS,
      ChannelArgMilliseconds(options.keepalive_timeout_seconds, INT_MAX));
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder->AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  builder->AddChannelArgument(
      GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
      kMinClientPingIntervalMs);
  builder->AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, kMaxPingStrikes);
  builder->AddChannelArgument(
      GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS,
      ChannelArgMilliseconds(options.handshake_timeout_seconds, INT_MAX));
  if (options.max_connection_idle_seconds > 0) {
    builder->AddChannelArgument(
        GRPC_ARG_MAX_CONNECTION_IDLE_MS,
        ChannelArgMilliseconds(options.max_connection_idle_seconds, INT_MAX));
  }
  if (options.max_connection_age_seconds > 0) {
    builder->AddChannelArgument(
        GRPC_ARG_MAX_CONNECTION_AGE_MS,
        ChannelArgMilliseconds(options.max_connection_age_seconds, INT_MAX));
    builder->AddChannelArgument(
        GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
        ChannelArgMilliseconds(options.max_connection_age_grace_seconds, 0));
  }
}

}  // namespace ik::server
