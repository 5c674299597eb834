// Message sizes, the memory guard's bound and the limit-flag checks; see
// server_limits.h.
#include "server/server_limits.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include "server/service/message_shapes.h"
#include "server/transport/http_server.h"
#include "server/transport/transport_config.h"

namespace ik::server {
namespace {

absl::Status CheckSeconds(const char* flag, double seconds, bool zero_ok) {
  if (std::isfinite(seconds) && seconds <= kMaxChannelArgSeconds &&
      (seconds > 0.0 || (zero_ok && seconds == 0.0))) {
    return absl::OkStatus();
  }
  std::ostringstream message;
  message << flag << " must be " << (zero_ok ? ">= 0" : "> 0")
          << " and at most " << kMaxChannelArgSeconds << " seconds, got "
          << seconds;
  return absl::InvalidArgumentError(message.str());
}

// Largest value of the flag `cap` names whose shapes' message limits (those
// of the kBatchShapes it caps) still fit gRPC's int sizes.
std::size_t EntryCapLimit(EntryCap cap) {
  std::size_t limit = std::numeric_limits<std::size_t>::max();
  for (const BatchShape* shape : kBatchShapes) {
    if (shape->cap != cap) continue;
    for (const MessageShape* message : {&shape->request, &shape->answer}) {
      limit =
          std::min(limit, (static_cast<std::size_t>(INT_MAX) -
                           kMessageHeadroomBytes - MaxFixedBytes(*message)) /
                              BytesPerTarget(*message));
    }
  }
  return limit;
}

// The batch method whose request is the largest under `limits`.
const BatchShape& LargestRequestShape(const BatchLimits& limits) {
  const BatchShape* largest = kBatchShapes.front();
  for (const BatchShape* shape : kBatchShapes) {
    if (MaxMessageBytes(shape->request, BindingCapOf(*shape, limits).entries) >
        MaxMessageBytes(largest->request,
                        BindingCapOf(*largest, limits).entries)) {
      largest = shape;
    }
  }
  return *largest;
}

}  // namespace

BatchLimits BatchLimitsOf(const ServerOptions& options) {
  return {.max_batch = options.max_batch, .max_chains = options.max_chains};
}

std::size_t MaxMemoryMbLimit() {
  return std::numeric_limits<std::size_t>::max() >> 20;
}

std::size_t MaxReceiveMessageBytes(const BatchLimits& limits) {
  return LargestRequestBytes(limits) + kMessageHeadroomBytes;
}

std::size_t MaxSendMessageBytes(const BatchLimits& limits) {
  return LargestAnswerBytes(limits) + kMessageHeadroomBytes;
}

std::size_t MemoryGuardBytes(std::size_t max_memory_mb,
                             const BatchLimits& limits, std::size_t threads) {
  if (max_memory_mb == 0) return 0;
  const std::size_t batch_bytes =
      MaxReceiveMessageBytes(limits) + MaxSendMessageBytes(limits);
  return ((max_memory_mb + kMemoryGuardAllowanceMb +
           kMemoryGuardSanitizerAllowanceMb)
          << 20) +
         threads * (kQueuedBatchesPerWorker + 1) * batch_bytes;
}

std::size_t MaxBatchLimit() { return EntryCapLimit(EntryCap::kMaxBatch); }

std::size_t MaxChainsLimit() { return EntryCapLimit(EntryCap::kMaxChains); }

absl::Status CheckServerLimits(const ServerOptions& options) {
  if (options.max_batch < 1 || options.max_batch > MaxBatchLimit()) {
    return absl::InvalidArgumentError(
        "--max-batch must be in [1, " + std::to_string(MaxBatchLimit()) +
        "], got " + std::to_string(options.max_batch));
  }
  if (options.max_chains < 1 || options.max_chains > MaxChainsLimit()) {
    return absl::InvalidArgumentError(
        "--max-chains must be in [1, " + std::to_string(MaxChainsLimit()) +
        "], got " + std::to_string(options.max_chains));
  }
  if (options.max_concurrent_streams < 1 ||
      options.max_concurrent_streams > static_cast<std::uint32_t>(INT_MAX)) {
    return absl::InvalidArgumentError(
        "--max-concurrent-streams must be in [1, " + std::to_string(INT_MAX) +
        "], got " + std::to_string(options.max_concurrent_streams));
  }
  if (options.max_memory_mb > MaxMemoryMbLimit()) {
    return absl::InvalidArgumentError("--max-memory-mb must be at most " +
                                      std::to_string(MaxMemoryMbLimit()) +
                                      ", got " +
                                      std::to_string(options.max_memory_mb));
  }
  // gRPC cancels a stream whose message does not fit the quota, so a smaller
  // quota would refuse every full-size batch.
  const BatchLimits limits = BatchLimitsOf(options);
  const std::size_t request_mb =
      (MaxReceiveMessageBytes(limits) + (1 << 20) - 1) >> 20;
  if (options.max_memory_mb > 0 && options.max_memory_mb < request_mb) {
    const BatchShape& largest = LargestRequestShape(limits);
    const BindingCap cap = BindingCapOf(largest, limits);
    return absl::InvalidArgumentError(
        "--max-memory-mb " + std::to_string(options.max_memory_mb) +
        " cannot hold one " + std::string(cap.flag) + " request of " +
        std::to_string(cap.entries) + " " + std::string(largest.entries) +
        " (" + std::to_string(request_mb) + " MiB); raise it or lower " +
        std::string(cap.flag));
  }
  const struct {
    const char* flag;
    double seconds;
    bool zero_ok;
  } times[] = {
      {"--keepalive-seconds", options.keepalive_seconds, true},
      {"--keepalive-timeout-seconds", options.keepalive_timeout_seconds, false},
      {"--max-connection-idle-seconds", options.max_connection_idle_seconds,
       true},
      {"--max-connection-age-seconds", options.max_connection_age_seconds,
       true},
      {"--grace-period-seconds", options.grace_period_seconds, true},
      {"--handshake-timeout-seconds", options.handshake_timeout_seconds, false},
  };
  for (const auto& t : times) {
    if (absl::Status s = CheckSeconds(t.flag, t.seconds, t.zero_ok); !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = CheckHttpLimits("--http-", options.http_limits);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckHttpLimits("--metrics-", options.metrics_limits);
      !s.ok()) {
    return s;
  }
  if (!(options.verify_sample >= 0.0 && options.verify_sample <= 1.0)) {
    return absl::InvalidArgumentError(
        "--verify-sample must be in [0, 1], got " +
        std::to_string(options.verify_sample));
  }
  return absl::OkStatus();
}

}  // namespace ik::server
