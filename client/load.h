// `ik load`: a bounded closed-loop load generator. Each of `concurrency`
// threads sends its next call when the previous one finishes, until the
// duration has passed or max_calls calls have started, whichever comes first.
#ifndef IK_CLIENT_LOAD_H_
#define IK_CLIENT_LOAD_H_

#include <chrono>
#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "client/channel.h"
#include "client/command_result.h"
#include "client/options.h"

namespace ik::client {

enum class LoadRpc {
  kSolve,   // One unary Solve per call.
  kBatch,   // One unary SolveBatch of batch_size targets per call.
  kStream,  // One request/response round trip on the thread's SolveStream.
};

inline constexpr std::int64_t kMaxLoadConcurrency = 1000;
inline constexpr std::int64_t kMaxLoadBatchSize = 1000000;
inline constexpr std::chrono::milliseconds kMaxLoadDuration =
    std::chrono::minutes(10);

// Parses "solve", "batch" or "stream". Error names `flag` and `text`.
absl::StatusOr<LoadRpc> ParseLoadRpc(std::string_view flag,
                                     std::string_view text);

// The name used on the command line, e.g. "stream".
std::string LoadRpcName(LoadRpc rpc);

// The limb `ik load` uses unless told otherwise: upper 104, lower 185.
inline LimbOptions DefaultLoadLimb() {
  LimbOptions limb;
  limb.upper_length = 104.0;
  limb.lower_length = 185.0;
  return limb;
}

struct LoadCommandOptions {
  LoadRpc rpc = LoadRpc::kSolve;
  int concurrency = 1;  // Threads, in [1, kMaxLoadConcurrency].
  std::chrono::milliseconds duration = std::chrono::seconds(10);  // <= 10 min.
  int batch_size = 100;        // Targets per SolveBatch call (rpc kBatch).
  std::int64_t max_calls = 0;  // Calls started in all, 0 = no limit.
  LimbOptions limb = DefaultLoadLimb();
  // SolveBatchRequest.answer_fields of every call (rpc kBatch); empty = all.
  std::vector<ik::v1::BatchAnswerField> answer_fields;
};

// Target number `index` of a deterministic spread over the disc of radius
// 1.25 * (upper + lower) around the root: some too close, most reachable,
// some too far. Limb units.
Point2 LoadTarget(const LimbOptions& limb, std::uint64_t index);

// What a run measured. Latencies are of successful calls, microseconds.
struct LoadReport {
  LoadRpc rpc = LoadRpc::kSolve;
  int concurrency = 0;
  double elapsed_seconds = 0.0;
  std::int64_t calls = 0;        // Completed calls, successful or not.
  std::int64_t ok_calls = 0;     // Successful calls.
  std::int64_t targets = 0;      // Targets answered by successful calls.
  std::int64_t error_count = 0;  // Failed calls (and failed stream ends).
  std::map<std::string, std::int64_t> errors;  // By status code name.
  std::int64_t p50_us = 0;
  std::int64_t p90_us = 0;
  std::int64_t p99_us = 0;
  std::int64_t p999_us = 0;  // 99.9th percentile.
  std::int64_t max_us = 0;
};

// Runs the load and returns what it measured; never fails as a whole (call
// failures are counted in the report). Bounded by options.duration plus one
// connection.timeout_seconds.
LoadReport RunLoad(const ConnectionOptions& connection,
                   const LoadCommandOptions& options);

// The report as "name: value" lines: rpc, concurrency, elapsed_s, calls,
// calls/s, targets, targets/s, latency_us (p50/p90/p99/max), errors (with
// counts by status code name when non-zero).
std::string FormatLoadReport(const LoadReport& report);

// Runs the load, writes the report to `out`. Returns Ok when no call failed,
// otherwise Failure naming the number of errors.
CommandResult RunLoadCommand(const ConnectionOptions& connection,
                             const LoadCommandOptions& options,
                             std::ostream& out);

}  // namespace ik::client

#endif  // IK_CLIENT_LOAD_H_
