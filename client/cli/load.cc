// `ik load`: its flags, help and handler; see commands.h.
#include "client/load.h"

#include <cstdint>
#include <iostream>
#include <memory>
#include <string>

#include "client/cli/commands.h"
#include "client/cli/shared_flags.h"

namespace ik::client::cli {
namespace {

constexpr char kLoadFooter[] =
    R"(Each of --concurrency threads sends its next call when its previous one
finishes, until --duration has passed or --max-calls calls have started,
whichever comes first; calls in flight then finish (each within --timeout-seconds).
  --rpc solve   one unary Solve per call
  --rpc batch   one unary SolveBatch of --batch-size targets per call, asking
                for the --answer-fields arrays only when given
  --rpc stream  one request/response round trip per call on the thread's own
                SolveStream (the stream's deadline: the run's end + --timeout-seconds)
Targets are a fixed spread over the disc of radius 1.25*(upper+lower) around
the root: too close, reachable and too far.
Prints rpc, concurrency, elapsed_s, calls, calls/s, targets, targets/s,
latency_us (p50, p90, p99, p99.9 and max of successful calls, microseconds) and
errors (the count, and by status code name, e.g. UNAVAILABLE=3).

Exit codes:
  0  no call failed
  1  at least one call (or a stream's end) failed (see the errors line)
  2  usage error)";

// The flags of `ik load` as typed.
struct LoadFlags {
  ConnectionFlags connection;
  LimbFlags limb;
  std::string rpc = "solve";
  std::string concurrency = "1";
  std::string duration = "10s";
  std::string batch_size = "100";
  std::string max_calls = "0";
  std::string answer_fields;
  CLI::Option* answer_fields_option = nullptr;
};

absl::StatusOr<LoadCommandOptions> ParseLoadFlags(const LoadFlags& flags) {
  LoadCommandOptions options;
  const absl::StatusOr<LimbOptions> limb = ParseLimbOptions(flags.limb);
  if (!limb.ok()) return limb.status();
  options.limb = *limb;
  const absl::StatusOr<LoadRpc> rpc = ParseLoadRpc("--rpc", flags.rpc);
  if (!rpc.ok()) return rpc.status();
  options.rpc = *rpc;
  const absl::StatusOr<std::int64_t> concurrency =
      ParseInteger("--concurrency", flags.concurrency, 1, kMaxLoadConcurrency);
  if (!concurrency.ok()) return concurrency.status();
  options.concurrency = static_cast<int>(*concurrency);
  const absl::StatusOr<std::chrono::milliseconds> duration =
      ParseDuration("--duration", flags.duration, kMaxLoadDuration);
  if (!duration.ok()) return duration.status();
  options.duration = *duration;
  const absl::StatusOr<std::int64_t> batch_size =
      ParseInteger("--batch-size", flags.batch_size, 1, kMaxLoadBatchSize);
  if (!batch_size.ok()) return batch_size.status();
  options.batch_size = static_cast<int>(*batch_size);
  const absl::StatusOr<std::int64_t> max_calls =
      ParseInteger("--max-calls", flags.max_calls, 0, INT64_MAX);
  if (!max_calls.ok()) return max_calls.status();
  options.max_calls = *max_calls;
  if (flags.answer_fields_option->count() > 0) {
    if (options.rpc != LoadRpc::kBatch) {
      return absl::InvalidArgumentError(
          "--answer-fields: only with --rpc batch, got --rpc " +
          LoadRpcName(options.rpc));
    }
    const auto fields = ParseAnswerFields(
        "--answer-fields", flags.answer_fields, /*spatial=*/false);
    if (!fields.ok()) return fields.status();
    options.answer_fields = *fields;
  }
  return options;
}

}  // namespace

Command AddLoadCommand(CLI::App& app) {
  auto flags = std::make_shared<LoadFlags>();
  CLI::App* load =
      app.add_subcommand("load",
                         "Closed-loop load generator for Solve, SolveBatch or "
                         "SolveStream");
  load->add_option("--rpc", flags->rpc,
                   "What one call is (default solve); see below")
      ->type_name("solve|batch|stream");
  load->add_option("--concurrency", flags->concurrency,
                   "Threads, each with one call in flight, 1..1000 "
                   "(default 1)")
      ->type_name("N");
  load->add_option("--duration", flags->duration,
                   "How long to send: 500ms, 10s, 1m...; at most 10m "
                   "(default 10s)")
      ->type_name("DURATION");
  load->add_option("--batch-size", flags->batch_size,
                   "Targets per call with --rpc batch, 1..1000000 "
                   "(default 100)")
      ->type_name("K");
  load->add_option("--max-calls", flags->max_calls,
                   "Stop after this many calls in all; 0 = no limit "
                   "(default 0)")
      ->type_name("M");
  flags->answer_fields_option =
      load->add_option("--answer-fields", flags->answer_fields,
                       "With --rpc batch: the answer arrays to ask for, as "
                       "ik batch --answer-fields (default all)")
          ->type_name("NAME,...");
  AddLimbFlags(load, &flags->limb, /*defaults=*/true);
  AddConnectionFlags(load, &flags->connection);
  load->footer(kLoadFooter);

  return {load, [flags]() {
            const absl::StatusOr<ConnectionOptions> connection =
                ParseConnectionFlags(flags->connection);
            if (!connection.ok()) return UsageError(connection.status());
            const absl::StatusOr<LoadCommandOptions> options =
                ParseLoadFlags(*flags);
            if (!options.ok()) return UsageError(options.status());
            return RunLoadCommand(*connection, *options, std::cout);
          }};
}

}  // namespace ik::client::cli
