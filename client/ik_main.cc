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
#include "client/reach_options.h"
#include "client/solve.h"
#include "client/solve3.h"
#include "common/allocator_tuning.h"
#include "common/version.h"

namespace {

using ik::client::CommandResult;
using ik::client::ExitCode;

constexpr char kFooter[] =
    R"(Every command takes --server HOST:PORT (default 127.0.0.1:50051) and
--timeout SECONDS (deadline per call, default 10), and for a TLS server
--tls-ca FILE (plus --tls-cert/--tls-key FILE for mutual TLS, and
--tls-server-name NAME). --server also takes a list of IP:PORT addresses
(127.0.0.1:50051,127.0.0.1:50052) or a resolver URI (dns:///NAME:PORT), and
--lb round_robin spreads calls over every address (default pick_first: one at
a time). Run 'ik COMMAND --help' for a command's flags, input and output.

Exit codes:
  0  success; for health: the service is SERVING
  1  an RPC failed or the server could not be reached, output could not be
     written, or (load) at least one error was counted
  2  usage error: bad flag or value, unreadable --in or unwritable --out,
     malformed batch input; nothing was sent
  3  health only: the server answered, but not SERVING (NOT_SERVING,
     UNKNOWN, or SERVICE_UNKNOWN for a service it does not know))";

// The text of --server, --timeout, --lb and the --tls-* flags.
struct CommonFlags {
  std::string server = "127.0.0.1:50051";
  std::string timeout = "10";
  std::string lb = "pick_first";
  ik::client::TlsFlags tls;
};

void AddCommonFlags(CLI::App* command, CommonFlags* flags) {
  command
      ->add_option("--server", flags->server,
                   "Server address host:port, a list IP:PORT,IP:PORT,... or "
                   "a gRPC target URI such as dns:///NAME:PORT (default "
                   "127.0.0.1:50051)")
      ->type_name("HOST:PORT");
  command
      ->add_option("--lb", flags->lb,
                   "How calls spread over the addresses --server resolves "
                   "to: pick_first (one at a time) or round_robin (every "
                   "ready one in turn) (default pick_first)")
      ->type_name("pick_first|round_robin");
  command
      ->add_option("--timeout", flags->timeout,
                   "Deadline per call, seconds, (0, 86400] (default 10)")
      ->type_name("SECONDS");
  command->add_flag("--tls", flags->tls.tls,
                    "Connect with TLS (implied by the other --tls-* flags); "
                    "without --tls-ca the server must chain to gRPC's "
                    "default roots");
  command
      ->add_option("--tls-ca", flags->tls.ca,
                   "PEM CA certificates the server's certificate must chain "
                   "to (turns TLS on)")
      ->type_name("FILE");
  command
      ->add_option("--tls-cert", flags->tls.cert,
                   "PEM client certificate chain, for a server that requires "
                   "one (mutual TLS; needs --tls-key)")
      ->type_name("FILE");
  command->add_option("--tls-key", flags->tls.key, "PEM key of --tls-cert")
      ->type_name("FILE");
  command
      ->add_option("--tls-server-name", flags->tls.server_name,
                   "Name the server's certificate must hold, when it is not "
                   "the host of --server (turns TLS on)")
      ->type_name("NAME");
}

// --server, --timeout and the TLS flags (files read) as ConnectionOptions.
ik::client::ParseResult<ik::client::ConnectionOptions> ParseConnection(
    const CommonFlags& flags) {
  auto connection =
      ik::client::ParseConnectionOptions(flags.server, flags.timeout);
  if (!connection.ok()) return connection;
  const auto lb = ik::client::ParseLoadBalancing("--lb", flags.lb);
  if (!lb.ok()) {
    return ik::client::ParseResult<ik::client::ConnectionOptions>::Error(
        lb.error);
  }
  connection.value.load_balancing = lb.value;
  auto tls = ik::client::LoadTlsOptions(flags.tls);
  if (!tls.ok()) {
    return ik::client::ParseResult<ik::client::ConnectionOptions>::Error(
        tls.error);
  }
  connection.value.tls = std::move(tls.value);
  return connection;
}

// The limb flags; `defaults` says whether --upper/--lower have the load
// defaults (104, 185) or are required.
void AddLimbFlags(CLI::App* command, ik::client::LimbFlags* flags,
                  bool defaults) {
  CLI::Option* upper =
      command->add_option("--upper", flags->upper,
                          std::string("Upper bone length, root to elbow, > 0") +
                              (defaults ? " (default 104)" : ""));
  CLI::Option* lower =
      command->add_option("--lower", flags->lower,
                          std::string("Lower bone length, elbow to end, > 0") +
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
                   "Shoulder (limb root) position (default 0,0)")
      ->type_name("X,Y");
  command
      ->add_option("--bend", flags->bend,
                   "Elbow angle sign; positive = lower bone turns "
                   "counter-clockwise (default positive)")
      ->type_name("positive|negative");
  command
      ->add_option("--tolerance", flags->tolerance,
                   "Reach tolerance, >= 0; 0 = 1e-9*(upper+lower) "
                   "(default 0)")
      ->type_name("T");
}

// --limits, --stretch and --soften; `options` receives the CLI11 options so
// that main can tell which were given.
struct ReachFlagOptions {
  CLI::Option* limits;
  CLI::Option* stretch;
  CLI::Option* soften;
};

ReachFlagOptions AddReachFlags(CLI::App* command, ik::client::ReachFlags* flags,
                               const char* limits_unit) {
  return {
      command
          ->add_option("--limits", flags->limits,
                       std::string("Joint limits: shoulder angle (from +x) "
                                   "and elbow angle (relative) bounds, ") +
                           limits_unit +
                           ", each within [-pi, pi], min <= max; the answer "
                           "respects them (LIMITED when no pose reaches)")
          ->type_name("SMIN,SMAX,EMIN,EMAX"),
      command
          ->add_option("--stretch", flags->stretch,
                       "Stretch both bones by up to MAX_RATIO (>= 1) to "
                       "reach a target beyond reach")
          ->type_name("MAX_RATIO"),
      command
          ->add_option("--soften", flags->soften,
                       "Soft IK in [0, 1] (0 = off): near full extension the "
                       "end approaches the target smoothly")
          ->type_name("S")};
}

// Marks which reach flags were given.
void NoteGiven(const ReachFlagOptions& options, ik::client::ReachFlags* flags) {
  flags->limits_given = options.limits->count() > 0;
  flags->stretch_given = options.stretch->count() > 0;
  flags->soften_given = options.soften->count() > 0;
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
  ik::TuneAllocatorForLargeMessages();
  CLI::App app{
      "ik: command-line client of ikd, the two-bone inverse kinematics gRPC "
      "service.\nLengths and positions share one unit of your choosing; "
      "angles are radians,\ncounter-clockwise positive (solve --degrees "
      "prints degrees).",
      "ik"};
  app.set_version_flag("--version", std::string("ik ") + ik::kVersion);
  app.require_subcommand(1);
  app.footer(kFooter);
  app.get_formatter()->column_width(30);

  // ik solve
  CommonFlags solve_common;
  ik::client::LimbFlags solve_limb;
  std::string solve_target;
  std::string solve_reference = "1,0";
  bool solve_degrees = false;
  bool solve_json = false;
  CLI::App* solve = app.add_subcommand(
      "solve", "Solve one target (IkService.Solve) and print the answer");
  AddLimbFlags(solve, &solve_limb, /*defaults=*/false);
  solve->add_option("--target", solve_target, "Target point, limb units")
      ->type_name("X,Y")
      ->required();
  solve
      ->add_option("--reference-direction", solve_reference,
                   "Upper bone direction for a target at the root "
                   "(default 1,0)")
      ->type_name("X,Y");
  solve->add_flag("--degrees", solve_degrees,
                  "Angles in degrees, not radians (with --json too: the "
                  "angle fields then hold degrees)");
  solve->add_flag("--json", solve_json,
                  "Print the SolveResponse as protobuf canonical JSON "
                  "(zero values included)");
  ik::client::ReachFlags solve_reach;
  const ReachFlagOptions solve_reach_options =
      AddReachFlags(solve, &solve_reach, "radians (degrees with --degrees)");
  AddCommonFlags(solve, &solve_common);
  solve->footer(
      R"(Prints the outcome (REACHED, REACHED_SINGULAR, TOO_FAR, TOO_CLOSE,
TARGET_AT_ROOT or, with --limits, LIMITED), the pose for the requested bend
(shoulder angle from +x, elbow angle relative to the upper bone, elbow and end
positions), the miss distance |end - target|, stretch_factor with --stretch,
soften_distance (how far softening held the end back) with --soften and,
when present (REACHED without --limits or softening), the opposite bend's
pose. Numbers are printed so that they read back exactly. --limits cannot be
combined with --stretch or --soften, nor --stretch with --soften.

Exit codes:
  0  answered, whatever the outcome
  1  the call failed: "ik: Solve failed: CODE: message" (e.g. INVALID_ARGUMENT
     from the server for a length <= 0, or UNAVAILABLE)
  2  usage error (bad flag or value, e.g. a non-finite number))");

  // ik batch
  CommonFlags batch_common;
  ik::client::LimbFlags batch_limb;
  std::string batch_in;
  std::string batch_out;
  std::string batch_format = "csv";
  std::string batch_chunk = std::to_string(ik::client::kDefaultChunkSize);
  CLI::App* batch = app.add_subcommand(
      "batch",
      "Solve many targets for one limb (IkService.SolveBatch), CSV or JSONL");
  AddLimbFlags(batch, &batch_limb, /*defaults=*/false);
  batch->add_option("--in", batch_in, "Targets file, - for stdin")
      ->type_name("FILE|-")
      ->required();
  batch
      ->add_option("--out", batch_out,
                   "Results file (created or truncated), - for stdout")
      ->type_name("FILE|-")
      ->required();
  batch
      ->add_option("--format", batch_format,
                   "Format of both --in and --out (default csv)")
      ->type_name("csv|jsonl");
  batch
      ->add_option("--chunk-size", batch_chunk,
                   "Targets per SolveBatch call, >= 1, at most the server's "
                   "--max-batch (default 10000)")
      ->type_name("N");
  ik::client::ReachFlags batch_reach;
  const ReachFlagOptions batch_reach_options =
      AddReachFlags(batch, &batch_reach, "radians");
  AddCommonFlags(batch, &batch_common);
  batch->footer(R"(Input (--in):
  csv    a header row x,y, then one row x,y per target
  jsonl  one JSON object {"x": X, "y": Y} per line (other keys are ignored)
  Blank lines are skipped. Every line is checked before anything is sent.
Output (--out), one result per target in input order:
  csv    header row x,y,outcome,shoulder_angle,elbow_angle,miss_distance,
         end_x,end_y, then one row per target
  jsonl  one JSON object per line with those keys
  x,y echo the target; outcome is the enum name (e.g. REACHED); angles are
  radians; numbers are printed so that they read back exactly. With
  --stretch a stretch_factor column follows, with --soften a soften_distance
  column (in jsonl: keys of those names).
Targets are sent as SolveBatch calls of --chunk-size targets, one at a time,
each with its own --timeout deadline.

Exit codes:
  0  every target answered
  1  a call failed ("ik: SolveBatch failed: CODE: message"; the output then
     holds the chunks answered before it) or writing the output failed
  2  usage error, unreadable --in, unwritable --out, or malformed input (the
     message names the line number and the bad value); nothing was sent)");

  // ik health
  CommonFlags health_common;
  std::string health_service = ik::client::kDefaultHealthService;
  CLI::App* health = app.add_subcommand(
      "health", "Check the server's health (grpc.health.v1.Health/Check)");
  health
      ->add_option("--service", health_service,
                   "Service to ask about, \"\" = the whole server "
                   "(default ik.v1.IkService)")
      ->type_name("NAME");
  AddCommonFlags(health, &health_common);
  health->footer(
      R"(Prints the status on one line: SERVING, NOT_SERVING, UNKNOWN, or
SERVICE_UNKNOWN when the server does not know the service (NOT_FOUND).

Exit codes:
  0  SERVING
  1  the server could not be reached (e.g. UNAVAILABLE, DEADLINE_EXCEEDED) or
     the call failed otherwise: "ik: Health.Check failed: CODE: message"
  2  usage error
  3  the server answered, but not SERVING (NOT_SERVING, UNKNOWN,
     SERVICE_UNKNOWN))");

  // ik load
  CommonFlags load_common;
  ik::client::LimbFlags load_limb;
  std::string load_rpc = "solve";
  std::string load_concurrency = "1";
  std::string load_duration = "10s";
  std::string load_batch_size = "100";
  std::string load_max_calls = "0";
  CLI::App* load =
      app.add_subcommand("load",
                         "Closed-loop load generator for Solve, SolveBatch or "
                         "SolveStream");
  load->add_option("--rpc", load_rpc,
                   "What one call is (default solve); see below")
      ->type_name("solve|batch|stream");
  load->add_option("--concurrency", load_concurrency,
                   "Threads, each with one call in flight, 1..1000 "
                   "(default 1)")
      ->type_name("N");
  load->add_option("--duration", load_duration,
                   "How long to send: 500ms, 10s, 1m...; at most 10m "
                   "(default 10s)")
      ->type_name("DURATION");
  load->add_option("--batch-size", load_batch_size,
                   "Targets per call with --rpc batch, 1..1000000 "
                   "(default 100)")
      ->type_name("K");
  load->add_option("--max-calls", load_max_calls,
                   "Stop after this many calls in all; 0 = no limit "
                   "(default 0)")
      ->type_name("M");
  AddLimbFlags(load, &load_limb, /*defaults=*/true);
  AddCommonFlags(load, &load_common);
  load->footer(
      R"(Each of --concurrency threads sends its next call when its previous one
finishes, until --duration has passed or --max-calls calls have started,
whichever comes first; calls in flight then finish (each within --timeout).
  --rpc solve   one unary Solve per call
  --rpc batch   one unary SolveBatch of --batch-size targets per call
  --rpc stream  one request/response round trip per call on the thread's own
                SolveStream (the stream's deadline: the run's end + --timeout)
Targets are a fixed spread over the disc of radius 1.25*(upper+lower) around
the root: too close, reachable and too far.
Prints rpc, concurrency, elapsed_s, calls, calls/s, targets, targets/s,
latency_us (p50, p90, p99, p99.9 and max of successful calls, microseconds) and
errors (the count, and by status code name, e.g. UNAVAILABLE=3).

Exit codes:
  0  no call failed
  1  at least one call (or a stream's end) failed (see the errors line)
  2  usage error)");

  // ik solve3 (the spatial limb with a pole)
  CommonFlags solve3_common;
  std::string solve3_upper, solve3_lower, solve3_root = "0,0,0";
  std::string solve3_target, solve3_pole, solve3_tolerance = "0";
  std::string solve3_stretch, solve3_soften = "0";
  bool solve3_json = false;
  CLI::App* solve3 = app.add_subcommand(
      "solve3",
      "Solve one target for a spatial limb with a pole (IkService.Solve3)");
  solve3->add_option("--upper", solve3_upper, "Upper bone length, > 0")
      ->type_name("LENGTH")
      ->required();
  solve3->add_option("--lower", solve3_lower, "Lower bone length, > 0")
      ->type_name("LENGTH")
      ->required();
  solve3->add_option("--root", solve3_root, "Limb root (default 0,0,0)")
      ->type_name("X,Y,Z");
  solve3->add_option("--target", solve3_target, "Target point, limb units")
      ->type_name("X,Y,Z")
      ->required();
  solve3
      ->add_option("--pole", solve3_pole,
                   "Pole (hint) point: the elbow bends toward it, in the "
                   "plane through root, target and pole")
      ->type_name("X,Y,Z")
      ->required();
  solve3
      ->add_option("--tolerance", solve3_tolerance,
                   "Reach tolerance, >= 0; 0 = 1e-9*(upper+lower) (default 0)")
      ->type_name("T");
  solve3
      ->add_option("--stretch", solve3_stretch,
                   "Let both bones stretch by up to this ratio (>= 1) to "
                   "reach a target beyond reach (default off)")
      ->type_name("MAX_RATIO");
  solve3
      ->add_option("--soften", solve3_soften,
                   "Soft IK near full extension, in [0, 1]; 0 = off "
                   "(default 0)")
      ->type_name("S");
  solve3->add_flag("--json", solve3_json,
                   "Print the Solve3Response as protobuf canonical JSON");
  AddCommonFlags(solve3, &solve3_common);
  solve3->footer(
      R"(Prints the outcome, elbow and end positions, elbow_angle (the interior
bend in radians, 0 = straight, pi = folded), bend_normal (unit normal of the
bend plane), miss_distance, stretch_factor and soften_distance. A pole on the
root-target line (or at the root or the target) falls back to world +z
(perpendicular to the target direction; +x when that is along z).

Exit codes:
  0  answered, whatever the outcome
  1  the call failed: "ik: Solve3 failed: CODE: message"
  2  usage error (bad flag or value))");

  // ik batch --3d
  bool batch_3d = false;
  std::string batch_pole;
  batch->add_flag("--3d", batch_3d,
                  "Spatial limb (IkService.Solve3Batch): --root X,Y,Z, "
                  "--pole X,Y,Z, targets x,y,z");
  batch
      ->add_option("--pole", batch_pole,
                   "With --3d: the pole for every target (required)")
      ->type_name("X,Y,Z");

  // CLI11 would only say "A subcommand is required" for a mistyped command.
  const std::string first = argc > 1 ? argv[1] : "-";
  if (first.empty() ||
      (first[0] != '-' && first != "solve" && first != "batch" &&
       first != "health" && first != "load" && first != "solve3")) {
    return UsageError(std::string("unknown command '") + argv[1] +
                      "', expected solve, solve3, batch, health or load (see "
                      "ik --help)");
  }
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
    const auto connection = ParseConnection(solve_common);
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
    NoteGiven(solve_reach_options, &solve_reach);
    const auto reach = ik::client::ParseReachOptions(solve_reach, options.unit);
    if (!reach.ok()) return UsageError(reach.error);
    options.reach = reach.value;
    return Finish(ik::client::RunSolve(connection.value, options, std::cout));
  }

  if (solve3->parsed()) {
    const auto connection = ParseConnection(solve3_common);
    if (!connection.ok()) return UsageError(connection.error);
    ik::client::Solve3Options options;
    const auto upper = ik::client::ParseFiniteNumber("--upper", solve3_upper);
    if (!upper.ok()) return UsageError(upper.error);
    const auto lower = ik::client::ParseFiniteNumber("--lower", solve3_lower);
    if (!lower.ok()) return UsageError(lower.error);
    const auto root = ik::client::ParsePoint3("--root", solve3_root);
    if (!root.ok()) return UsageError(root.error);
    const auto target = ik::client::ParsePoint3("--target", solve3_target);
    if (!target.ok()) return UsageError(target.error);
    const auto pole = ik::client::ParsePoint3("--pole", solve3_pole);
    if (!pole.ok()) return UsageError(pole.error);
    const auto tolerance =
        ik::client::ParseFiniteNumber("--tolerance", solve3_tolerance);
    if (!tolerance.ok()) return UsageError(tolerance.error);
    const auto soften =
        ik::client::ParseFiniteNumber("--soften", solve3_soften);
    if (!soften.ok()) return UsageError(soften.error);
    if (solve3->count("--stretch") > 0) {
      const auto stretch =
          ik::client::ParseFiniteNumber("--stretch", solve3_stretch);
      if (!stretch.ok()) return UsageError(stretch.error);
      options.limb.stretch_max_ratio = stretch.value;
    }
    options.limb.upper_length = upper.value;
    options.limb.lower_length = lower.value;
    options.limb.root = root.value;
    options.limb.pole = pole.value;
    options.limb.tolerance = tolerance.value;
    options.limb.soften = soften.value;
    options.target = target.value;
    options.json = solve3_json;
    return Finish(ik::client::RunSolve3(connection.value, options, std::cout));
  }

  if (batch->parsed() && !batch_3d && batch->count("--pole") > 0) {
    return UsageError("--pole: only with --3d (see ik batch --help)");
  }
  if (batch->parsed() && batch_3d) {
    const auto connection = ParseConnection(batch_common);
    if (!connection.ok()) return UsageError(connection.error);
    if (batch->count("--bend") > 0) {
      return UsageError(
          "--bend: not used with --3d (the pole chooses the side)");
    }
    if (batch->count("--pole") == 0) {
      return UsageError("--pole: required with --3d (see ik batch --help)");
    }
    NoteGiven(batch_reach_options, &batch_reach);
    if (batch_reach.limits_given) {
      return UsageError("--limits: planar limbs only, not with --3d");
    }
    const auto reach = ik::client::ParseReachOptions(
        batch_reach, ik::client::AngleUnit::kRadians);
    if (!reach.ok()) return UsageError(reach.error);
    ik::client::Batch3Options options;
    if (reach.value.stretch) {
      options.limb.stretch_max_ratio = reach.value.stretch_max_ratio;
    }
    options.limb.soften = reach.value.soften;
    const auto upper =
        ik::client::ParseFiniteNumber("--upper", batch_limb.upper);
    if (!upper.ok()) return UsageError(upper.error);
    const auto lower =
        ik::client::ParseFiniteNumber("--lower", batch_limb.lower);
    if (!lower.ok()) return UsageError(lower.error);
    const auto root = ik::client::ParsePoint3(
        "--root", batch->count("--root") > 0 ? batch_limb.root : "0,0,0");
    if (!root.ok()) return UsageError(root.error);
    const auto pole = ik::client::ParsePoint3("--pole", batch_pole);
    if (!pole.ok()) return UsageError(pole.error);
    const auto tolerance =
        ik::client::ParseFiniteNumber("--tolerance", batch_limb.tolerance);
    if (!tolerance.ok()) return UsageError(tolerance.error);
    const auto format = ik::client::ParseBatchFormat("--format", batch_format);
    if (!format.ok()) return UsageError(format.error);
    const auto chunk =
        ik::client::ParseInteger("--chunk-size", batch_chunk, 1, INT32_MAX);
    if (!chunk.ok()) return UsageError(chunk.error);
    options.limb.upper_length = upper.value;
    options.limb.lower_length = lower.value;
    options.limb.root = root.value;
    options.limb.pole = pole.value;
    options.limb.tolerance = tolerance.value;
    options.format = format.value;
    options.chunk_size = chunk.value;
    options.in_path = batch_in;
    options.out_path = batch_out;
    return Finish(
        ik::client::RunBatch3(connection.value, options, std::cin, std::cout));
  }

  if (batch->parsed()) {
    const auto connection = ParseConnection(batch_common);
    if (!connection.ok()) return UsageError(connection.error);
    ik::client::BatchOptions options;
    const auto limb = ik::client::ParseLimbOptions(batch_limb);
    if (!limb.ok()) return UsageError(limb.error);
    options.limb = limb.value;
    const auto format = ik::client::ParseBatchFormat("--format", batch_format);
    if (!format.ok()) return UsageError(format.error);
    options.format = format.value;
    const auto chunk =
        ik::client::ParseInteger("--chunk-size", batch_chunk, 1, INT32_MAX);
    if (!chunk.ok()) return UsageError(chunk.error);
    options.chunk_size = chunk.value;
    options.in_path = batch_in;
    options.out_path = batch_out;
    NoteGiven(batch_reach_options, &batch_reach);
    const auto reach = ik::client::ParseReachOptions(
        batch_reach, ik::client::AngleUnit::kRadians);
    if (!reach.ok()) return UsageError(reach.error);
    options.reach = reach.value;
    return Finish(
        ik::client::RunBatch(connection.value, options, std::cin, std::cout));
  }

  if (health->parsed()) {
    const auto connection = ParseConnection(health_common);
    if (!connection.ok()) return UsageError(connection.error);
    ik::client::HealthOptions options;
    options.service = health_service;
    return Finish(ik::client::RunHealth(connection.value, options, std::cout));
  }

  // load
  const auto connection = ParseConnection(load_common);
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
  const auto duration = ik::client::ParseDuration("--duration", load_duration,
                                                  ik::client::kMaxLoadDuration);
  if (!duration.ok()) return UsageError(duration.error);
  options.duration = duration.value;
  const auto batch_size = ik::client::ParseInteger(
      "--batch-size", load_batch_size, 1, ik::client::kMaxLoadBatchSize);
  if (!batch_size.ok()) return UsageError(batch_size.error);
  options.batch_size = static_cast<int>(batch_size.value);
  const auto max_calls =
      ik::client::ParseInteger("--max-calls", load_max_calls, 0, INT64_MAX);
  if (!max_calls.ok()) return UsageError(max_calls.error);
  options.max_calls = max_calls.value;
  return Finish(
      ik::client::RunLoadCommand(connection.value, options, std::cout));
}
