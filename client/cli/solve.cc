// `ik solve`: its flags, help and handler; see commands.h.
#include "client/solve.h"

#include <iostream>
#include <memory>
#include <string>

#include "client/cli/commands.h"
#include "client/cli/shared_flags.h"

namespace ik::client::cli {
namespace {

constexpr char kSolveFooter[] =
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
  2  usage error (bad flag or value, e.g. a non-finite number))";

// The flags of `ik solve` as typed.
struct SolveFlags {
  ConnectionFlags connection;
  LimbFlags limb;
  std::string target;
  std::string reference = "1,0";
  bool degrees = false;
  bool json = false;
  ReachShapingFlags reach_shaping;
  ReachShapingCliOptions reach_shaping_options{};
};

absl::StatusOr<SolveCommandOptions> ParseSolveFlags(SolveFlags& flags) {
  SolveCommandOptions options;
  absl::StatusOr<LimbOptions> limb = ParseLimbOptions(flags.limb);
  if (!limb.ok()) return limb.status();
  options.limb = *limb;
  absl::StatusOr<Point2> target = ParsePoint("--target", flags.target);
  if (!target.ok()) return target.status();
  options.target = *target;
  absl::StatusOr<Point2> reference =
      ParsePoint("--reference-direction", flags.reference);
  if (!reference.ok()) return reference.status();
  options.reference_direction = *reference;
  options.unit = flags.degrees ? AngleUnit::kDegrees : AngleUnit::kRadians;
  options.json = flags.json;
  NoteGiven(flags.reach_shaping_options, &flags.reach_shaping);
  absl::StatusOr<ReachShaping> reach_shaping =
      ParseReachShaping(flags.reach_shaping, options.unit);
  if (!reach_shaping.ok()) return reach_shaping.status();
  options.reach_shaping = *reach_shaping;
  return options;
}

}  // namespace

Command AddSolveCommand(CLI::App& app) {
  auto flags = std::make_shared<SolveFlags>();
  CLI::App* solve = app.add_subcommand(
      "solve", "Solve one target (IkService.Solve) and print the answer");
  AddLimbFlags(solve, &flags->limb, /*defaults=*/false);
  solve->add_option("--target", flags->target, "Target point, limb units")
      ->type_name("X,Y")
      ->required();
  solve
      ->add_option("--reference-direction", flags->reference,
                   "Upper bone direction for a target at the root "
                   "(default 1,0)")
      ->type_name("X,Y");
  solve->add_flag("--degrees", flags->degrees,
                  "Angles in degrees, not radians (with --json too: the "
                  "angle fields then hold degrees)");
  solve->add_flag("--json", flags->json,
                  "Print the SolveResponse as protobuf canonical JSON "
                  "(zero values included)");
  flags->reach_shaping_options = AddReachShapingFlags(
      solve, &flags->reach_shaping, "radians (degrees with --degrees)");
  AddConnectionFlags(solve, &flags->connection);
  solve->footer(kSolveFooter);

  return {solve, [flags]() {
            const absl::StatusOr<ConnectionOptions> connection =
                ParseConnectionFlags(flags->connection);
            if (!connection.ok()) return UsageError(connection.status());
            const absl::StatusOr<SolveCommandOptions> options =
                ParseSolveFlags(*flags);
            if (!options.ok()) return UsageError(options.status());
            return RunSolve(*connection, *options, std::cout);
          }};
}

}  // namespace ik::client::cli
