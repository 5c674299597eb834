// ikd's size limits and the checks of its limit flags: message sizes that
// follow from --max-batch and --max-chains, the memory guard's bound that
// follows from
// --max-memory-mb, and the ranges every limit, time and fraction flag must
// fall in before IkdServer::Start() wires anything.
#ifndef IK_SERVER_SERVER_LIMITS_H_
#define IK_SERVER_SERVER_LIMITS_H_

#include <cstddef>

#include "absl/status/status.h"
#include "server/sanitizer_build.h"
#include "server/server_options.h"
#include "server/service/message_shapes.h"

namespace ik::server {

// The batch flags of `options`.
BatchLimits BatchLimitsOf(const ServerOptions& options);

// Large batches each worker may queue before further ones get
// RESOURCE_EXHAUSTED (the worker pool's queue is threads * this).
inline constexpr std::size_t kQueuedBatchesPerWorker = 4;

// What ikd's resident memory may exceed --max-memory-mb by before the memory
// guard sheds connections, in MiB, besides the worker pool's batches: ikd's
// code, stacks, metrics and allocator slack.
inline constexpr std::size_t kMemoryGuardAllowanceMb = 32;

// Sanitizer builds (server/sanitizer_build.h) hold memory that counts in RSS
// but is not ikd's data (ASan's quarantine alone holds 16-256 MiB); the guard
// leaves them this much more, in MiB, so that it sheds no client for memory
// the sanitizer holds.
inline constexpr std::size_t kMemoryGuardSanitizerAllowanceMb =
    kAddressSanitizerBuild || kThreadSanitizerBuild ? 512 : 0;

// The memory guard's bound in bytes: --max-memory-mb (gRPC's quota), plus
// kMemoryGuardAllowanceMb (and kMemoryGuardSanitizerAllowanceMb), plus the
// largest batches the worker pool may hold legitimately (`threads` workers,
// each running one and queueing kQueuedBatchesPerWorker, each the largest
// request and answer the message limits allow under `limits`). 0 when
// max_memory_mb is 0 (no quota, no guard).
std::size_t MemoryGuardBytes(std::size_t max_memory_mb,
                             const BatchLimits& limits, std::size_t threads);

// What the message limits leave beyond the largest valid message, in bytes:
// room for gRPC's framing, for repeated answer_fields and fields a newer
// client sends, and for a batch a few entries over its cap (at least 1,000
// targets, or 100 chains), so that such a batch reaches ikd and is refused
// naming --max-batch (--max-chains) rather than by gRPC's message-size check.
inline constexpr std::size_t kMessageHeadroomBytes = 64 * 1024;

// The receive-message limit ikd sets: the largest request of any batch
// method (server/service/message_shapes.h), each at its own cap under
// `limits` (--max-batch targets; min(--max-batch, --max-chains) chains), plus
// kMessageHeadroomBytes. At the defaults that is a Solve3Batch of 1,000,000
// targets with per-target poles and every option set (48 MB).
std::size_t MaxReceiveMessageBytes(const BatchLimits& limits);

// The send-message limit ikd sets: the largest answer of any batch method,
// each at its own cap under `limits`, plus kMessageHeadroomBytes (at the
// defaults a Solve3Batch answer of 1,000,000 targets with every array).
std::size_t MaxSendMessageBytes(const BatchLimits& limits);

// Largest --max-batch whose target batches' message limits still fit gRPC's
// int sizes.
std::size_t MaxBatchLimit();

// Largest --max-chains whose SolveJointsBatch message limits still fit
// gRPC's int sizes (whatever --max-batch is, since the smaller binds).
std::size_t MaxChainsLimit();

// Largest --max-memory-mb whose byte count fits a size_t.
std::size_t MaxMemoryMbLimit();

// OK when every limit in `options` is usable, else INVALID_ARGUMENT naming
// the flag and the value ("--max-batch must be in [1, N], got 0"): the
// batch sizes (--max-batch, --max-chains), streams per connection, the memory
// quota (which must hold the largest request), every keepalive, connection,
// grace and handshake
// time (finite, within what a millisecond channel argument holds, > 0 or
// also 0 where 0 means off), both HTTP ports' limits (CheckHttpLimits) and
// --verify-sample in [0, 1]. The TLS flags are checked by TlsModeFor
// (server/transport/tls_credentials.h).
absl::Status CheckServerLimits(const ServerOptions& options);

}  // namespace ik::server

#endif  // IK_SERVER_SERVER_LIMITS_H_
