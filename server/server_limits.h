// ikd's size limits and the checks of its limit flags: message sizes that
// follow from --max-batch, the memory guard's bound that follows from
// --max-memory-mb, and the ranges every limit, time and fraction flag must
// fall in before IkdServer::Start() wires anything.
#ifndef IK_SERVER_SERVER_LIMITS_H_
#define IK_SERVER_SERVER_LIMITS_H_

#include <cstddef>

#include "absl/status/status.h"
#include "server/sanitizer_build.h"
#include "server/server_options.h"

namespace ik::server {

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
// each running one and queueing kQueuedBatchesPerWorker, each a max_batch
// request and answer of the largest shape, as the message limits count them).
// 0 when max_memory_mb is 0 (no quota, no guard).
std::size_t MemoryGuardBytes(std::size_t max_memory_mb, std::size_t max_batch,
                             std::size_t threads);

// What the message limits leave beyond the largest valid message, in bytes:
// room for gRPC's framing, for repeated answer_fields and fields a newer
// client sends, and for a batch a few targets over --max-batch (at least
// 1,000 of any method), so that such a batch reaches ikd and is refused
// naming --max-batch rather than by gRPC's message-size check.
inline constexpr std::size_t kMessageHeadroomBytes = 64 * 1024;

// The receive-message limit ikd sets: the largest request of any batch
// method (server/service/message_shapes.h: a Solve3Batch with per-target poles
// and every option set) with `max_batch` targets, plus kMessageHeadroomBytes.
std::size_t MaxReceiveMessageBytes(std::size_t max_batch);

// The send-message limit ikd sets: the largest answer of any batch method
// (a Solve3Batch answer with every array) with `max_batch` targets, plus
// kMessageHeadroomBytes.
std::size_t MaxSendMessageBytes(std::size_t max_batch);

// Largest --max-batch whose message limits still fit gRPC's int sizes.
std::size_t MaxBatchLimit();

// Largest --max-memory-mb whose byte count fits a size_t.
std::size_t MaxMemoryMbLimit();

// OK when every limit in `options` is usable, else INVALID_ARGUMENT naming
// the flag and the value ("--max-batch must be in [1, N], got 0"): the
// batch size, streams per connection, the memory quota (which must hold one
// --max-batch request), every keepalive, connection, grace and handshake
// time (finite, within what a millisecond channel argument holds, > 0 or
// also 0 where 0 means off), both HTTP ports' limits (CheckHttpLimits) and
// --verify-sample in [0, 1]. The TLS flags are checked by TlsModeFor
// (server/transport/tls_credentials.h).
absl::Status CheckServerLimits(const ServerOptions& options);

}  // namespace ik::server

#endif  // IK_SERVER_SERVER_LIMITS_H_
