// ik: the command-line client of ikd. This file only declares and parses the
// flags (CLI11 subcommands) and hands typed options to ik::client.
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "client/batch.h"
#include "client/channel.h"
#include "client/command_result.h"
#include "client/health.h"
#include "client/load.h"
#include "client/options.h"
#include "client/solve.h"

namespace {

using ik::client::CommandResult;
using ik::client::ExitCode;

constexpr char kExitCodes[] = R"(Exit codes:
  0  success; for health: the service is SERVING
  1  an RPC failed or the server could not be reached, output could not be
     written, or (load) at least one call failed
  2  usage error: bad flag or value, unreadable --in or unwritable --out,
     malformed batch input; nothing was sent
  3  health only: the server answered, but not SERVING (NOT_SERVING,
     UNKNOWN, or SERVICE_UNKNOWN for a service it does not know))";

// The text of --server and --timeout.
struct CommonFlags {
  std::string server = "127.0.0.1:50051";
  std::string timeout = "10";
};

void AddCommonFlags(CLI::App* command, CommonFlags* flags) {
  command
      ->add_option("--server", flags->server,
                   "Server address host:port (default 127.0.0.1:50051)")
      ->type_name("HOST:PORT");
  command
      ->add_option("--timeout", flags->timeout,
                   "Deadline of each call, seconds, in (0, 86400] (default 10)")
      ->type_name("SECONDS");
}

// The limb flags; `defaults` says whether --upper/--lower have the load
// defaults (104, 185) or are required.
void AddLimbFlags(CLI::App* command, ik::client::LimbFlags* flags,
                  bool defaults) {
  CLI::Option* upper = command->add_option(
      "--upper", flags->upper,
      std::string("Upper bone length, root to elbow, limb units (the server "
                  "requires > 0)") +
          (defaults ? " (default 104)" : ""));
  CLI::Option* lower = command->add_option(
      "--lower", flags->lower,
      std::string("Lower bone length, elbow to end, limb units (the server "
                  "requires > 0)") +
          (defaults ? " (default 185)" : ""));
  upper->type_name("LENGTH");
  lower->type_name("LENGTH");
  if (defaults) {
    flags->upper = "104";
    flags->lower = "185";
  } else {
    upper->required();
    lower->required();
  }
  command
      ->add_option("--root", flags->root,
                   "Shoulder (limb root) position, limb units (default 0,0)")
      ->type_name("X,Y");
  command
      ->add_option("--bend", flags->bend,
                   "Sign of the elbow angle; positive turns the lower bone "
                   "counter-clockwise from the upper one (default positive)")
      ->type_name("positive|negative");
  command
      ->add_option("--tolerance", flags->tolerance,
                   "Reach tolerance, limb units, >= 0; 0 = the server default "
                   "1e-9*(upper+lower) (default 0)")
      ->type_name("T");
}

// Prints the result's message (if any) and returns its exit code.
int Finish(const CommandResult& result) {
  if (!result.message.empty()) std::cerr << "ik: " << result.message << "\n";
  return static_cast<int>(result.code);
}

int UsageError(const std::string& message) {
  return Finish(CommandResult::Usage(message));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ik: command-line client of ikd, the analytic two-bone inverse "
      "kinematics gRPC service (ik.v1.IkService). Lengths and positions share "
      "one unit of your choosing; angles are radians (counter-clockwise "
      "positive) unless --degrees.",
      "ik"};
  app.require_subcommand(1);
  app.footer(kExitCodes);
  app.get_formatter()->column_width(36);

  // ik solve
  CommonFlags solve_common;
  ik::client::LimbFlags solve_limb;
  std::string solve_target;
  std::string solve_reference = "1,0";
  bool solve_degrees = false;
  bool solve_json = false;
  CLI::App* solve = app.add_subcommand(
      "solve",
      "Solve one target (IkService.Solve) and print the outcome, both angles, "
      "elbow and end positions, the miss distance and, for REACHED, the pose "
      "of the opposite bend");
  AddLimbFlags(solve, &solve_limb, /*defaults=*/false);
  solve->add_option("--target", solve_target, "Target point, limb units")
      ->type_name("X,Y")
      ->required();
  solve
      ->add_option("--reference-direction", solve_reference,
                   "Where the upper bone points when the target is at the "
                   "root; any non-zero length (default 1,0)")
      ->type_name("X,Y");
  solve->add_flag("--degrees", solve_degrees,
                  "Print angles in degrees instead of radians; with --json the "
                  "angle fields then hold degrees too");
  solve->add_flag("--json", solve_json,
                  "Print the SolveResponse as protobuf canonical JSON "
                  "(camelCase names, zero values included) instead of text");
  AddCommonFlags(solve, &solve_common);
  solve->footer(
      "Exit codes: 0 answered (whatever the outcome), 1 the call failed "
      "(e.g. INVALID_ARGUMENT from the server), 2 usage error.");

  // ik batch
  CommonFlags batch_common;
  ik::client::LimbFlags batch_limb;
  std::string batch_in;
  std::string batch_out;
  std::string batch_format = "csv";
  std::string batch_chunk = std::to_string(ik::client::kDefaultChunkSize);
  CLI::App* batch = app.add_subcommand(
      "batch",
      "Solve many targets for one limb (IkService.SolveBatch, in chunks) and "
      "write one result per target, in input order");
  AddLimbFlags(batch, &batch_limb, /*defaults=*/false);
  batch
      ->add_option("--in", batch_in,
                   "Targets: CSV with the header row x,y, or (jsonl) one "
                   "object {\"x\":..,\"y\":..} per line; - for stdin. Blank "
                   "lines are skipped; everything is checked before anything "
                   "is sent")
      ->type_name("FILE|-")
      ->required();
  batch
      ->add_option("--out", batch_out,
                   "Results: CSV with the header row x,y,outcome,"
                   "shoulder_angle,elbow_angle,miss_distance,end_x,end_y, or "
                   "(jsonl) one object per line with those keys; - for "
                   "stdout. Angles in radians, numbers round-trip exactly, "
                   "outcome as its name (e.g. REACHED)")
      ->type_name("FILE|-")
      ->required();
  batch
      ->add_option("--format", batch_format,
                   "Format of both --in and --out (default csv)")
      ->type_name("csv|jsonl");
  batch
      ->add_option("--chunk-size", batch_chunk,
                   "Targets per SolveBatch call, >= 1; at most the server's "
                   "--max-batch (default 10000)")
      ->type_name("N");
  AddCommonFlags(batch, &batch_common);
  batch->footer(
      "Exit codes: 0 all answered, 1 a call failed (the output then holds "
      "the chunks answered before it) or writing failed, 2 usage error, "
      "unreadable --in, unwritable --out or malformed input (message names "
      "the line and the bad value; nothing is sent).");

  // ik health
  CommonFlags health_common;
  std::string health_service = ik::client::kDefaultHealthService;
  CLI::App* health = app.add_subcommand(
      "health",
      "Ask the server's grpc.health.v1.Health/Check and print the status "
      "(SERVING, NOT_SERVING, UNKNOWN or SERVICE_UNKNOWN)");
  health
      ->add_option("--service", health_service,
                   "Service to ask about; \"\" for the whole server (default "
                   "ik.v1.IkService)")
      ->type_name("NAME");
  AddCommonFlags(health, &health_common);
  health->footer(
      "Exit codes: 0 SERVING, 1 the server could not be reached or the call "
      "failed otherwise, 2 usage error, 3 the server answered anything but "
      "SERVING (NOT_SERVING, UNKNOWN, SERVICE_UNKNOWN).");

  // ik load
  CommonFlags load_common;
  ik::client::LimbFlags load_limb;
  std::string load_rpc = "solve";
  std::string load_concurrency = "1";
  std::string load_duration = "10s";
  std::string load_batch_size = "100";
  std::string load_max_calls = "0";
  CLI::App* load = app.add_subcommand(
      "load",
      "Closed-loop load generator: each of N threads sends its next call when "
      "the previous one finishes, until --duration has passed or --max-calls "
      "calls have started. Targets are a fixed spread over the disc of "
      "radius 1.25*(upper+lower) (too close, reachable and too far). Prints "
      "calls/s, targets/s, p50/p90/p99/max latency of successful calls "
      "(microseconds) and errors by status code");
  load->add_option("--rpc", load_rpc,
                   "What one call is: a Solve, a SolveBatch of --batch-size "
                   "targets, or one request/response round trip on the "
                   "thread's SolveStream (default solve)")
      ->type_name("solve|batch|stream");
  load->add_option("--concurrency", load_concurrency,
                   "Threads, each with one call in flight, 1..1000 (default 1)")
      ->type_name("N");
  load->add_option("--duration", load_duration,
                   "How long to send, like 500ms, 10s or 1m; at most 10m "
                   "(default 10s)")
      ->type_name("DURATION");
  load->add_option("--batch-size", load_batch_size,
                   "Targets per SolveBatch call with --rpc batch, 1..1000000 "
                   "(default 100)")
      ->type_name("K");
  load->add_option("--max-calls", load_max_calls,
                   "Stop after this many calls in all; 0 = no limit "
                   "(default 0)")
      ->type_name("M");
  AddLimbFlags(load, &load_limb, /*defaults=*/true);
  AddCommonFlags(load, &load_common);
  load->footer(
      "Exit codes: 0 no call failed, 1 at least one call failed (see the "
      "errors line), 2 usage error.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::string where = "ik";
    for (const CLI::App* command : app.get_subcommands()) {
      where += " " + command->get_name();
    }
    return UsageError(std::string(e.what()) + " (see " + where + " --help)");
  }

  if (solve->parsed()) {
    const auto connection = ik::client::ParseConnectionOptions(
        solve_common.server, solve_common.timeout);
    if (!connection.ok()) return UsageError(connection.error);
    ik::client::SolveOptions options;
    const auto limb = ik::client::ParseLimbOptions(solve_limb);
    if (!limb.ok()) return UsageError(limb.error);
    options.limb = limb.value;
    const auto target = ik::client::ParsePoint("--target", solve_target);
    if (!target.ok()) return UsageError(target.error);
    options.target = target.value;
    const auto reference =
        ik::client::ParsePoint("--reference-direction", solve_reference);
    if (!reference.ok()) return UsageError(reference.error);
    options.reference_direction = reference.value;
    options.unit = solve_degrees ? ik::client::AngleUnit::kDegrees
                                 : ik::client::AngleUnit::kRadians;
    options.json = solve_json;
    return Finish(ik::client::RunSolve(connection.value, options, std::cout));
  }

  if (batch->parsed()) {
    const auto connection = ik::client::ParseConnectionOptions(
        batch_common.server, batch_common.timeout);
    if (!connection.ok()) return UsageError(connection.error);
    ik::client::BatchOptions options;
    const auto limb = ik::client::ParseLimbOptions(batch_limb);
    if (!limb.ok()) return UsageError(limb.error);
    options.limb = limb.value;
    const auto format = ik::client::ParseBatchFormat("--format", batch_format);
    if (!format.ok()) return UsageError(format.error);
    options.format = format.value;
    const auto chunk = ik::client::ParseInteger("--chunk-size", batch_chunk, 1,
                                                INT32_MAX);
    if (!chunk.ok()) return UsageError(chunk.error);
    options.chunk_size = chunk.value;
    options.in_path = batch_in;
    options.out_path = batch_out;
    return Finish(ik::client::RunBatch(connection.value, options, std::cin,
                                       std::cout));
  }

  if (health->parsed()) {
    const auto connection = ik::client::ParseConnectionOptions(
        health_common.server, health_common.timeout);
    if (!connection.ok()) return UsageError(connection.error);
    ik::client::HealthOptions options;
    options.service = health_service;
    return Finish(ik::client::RunHealth(connection.value, options, std::cout));
  }

  // load
  const auto connection = ik::client::ParseConnectionOptions(
      load_common.server, load_common.timeout);
  if (!connection.ok()) return UsageError(connection.error);
  ik::client::LoadOptions options;
  const auto limb = ik::client::ParseLimbOptions(load_limb);
  if (!limb.ok()) return UsageError(limb.error);
  options.limb = limb.value;
  const auto rpc = ik::client::ParseLoadRpc("--rpc", load_rpc);
  if (!rpc.ok()) return UsageError(rpc.error);
  options.rpc = rpc.value;
  const auto concurrency = ik::client::ParseInteger(
      "--concurrency", load_concurrency, 1, ik::client::kMaxLoadConcurrency);
  if (!concurrency.ok()) return UsageError(concurrency.error);
  options.concurrency = static_cast<int>(concurrency.value);
  const auto duration = ik::client::ParseDuration(
      "--duration", load_duration, ik::client::kMaxLoadDuration);
  if (!duration.ok()) return UsageError(duration.error);
  options.duration = duration.value;
  const auto batch_size = ik::client::ParseInteger(
      "--batch-size", load_batch_size, 1, ik::client::kMaxLoadBatchSize);
  if (!batch_size.ok()) return UsageError(batch_size.error);
  options.batch_size = static_cast<int>(batch_size.value);
  const auto max_calls = ik::client::ParseInteger(
      "--max-calls", load_max_calls, 0, INT64_MAX);
  if (!max_calls.ok()) return UsageError(max_calls.error);
  options.max_calls = max_calls.value;
  return Finish(
      ik::client::RunLoadCommand(connection.value, options, std::cout));
}
