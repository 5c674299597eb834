// `ik solve3`: its flags, help and handler; see commands.h.
#include "client/solve_3d.h"

#include <iostream>
#include <memory>
#include <string>
#include <utility>

#include "client/cli/commands.h"
#include "client/cli/shared_flags.h"

namespace ik::client::cli {
namespace {

constexpr char kSolve3Footer[] =
    R"(Prints the outcome, elbow and end positions, elbow_angle (the interior
bend in radians, 0 = straight, pi = folded), bend_normal (unit normal of the
bend plane), miss_distance, stretch_factor and soften_distance. A pole on the
root-target line (or at the root or the target) falls back to world +z
(perpendicular to the target direction; +x when that is along z).

Exit codes:
  0  answered, whatever the outcome
  1  the call failed: "ik: Solve3 failed: CODE: message"
  2  usage error (bad flag or value))";

// The flags of `ik solve3` as typed.
struct Solve3Flags {
  ConnectionFlags connection;
  Limb3Flags limb;
  std::string target;
  ReachShapingFlags reach_shaping;
  ReachShapingCliOptions reach_shaping_options{};
  bool json = false;
};

absl::StatusOr<Solve3CommandOptions> ParseSolve3Flags(Solve3Flags& flags) {
  Solve3CommandOptions options;
  const absl::StatusOr<Vec3> target = ParseVec3("--target", flags.target);
  if (!target.ok()) return target.status();
  NoteGiven(flags.reach_shaping_options, &flags.reach_shaping);
  absl::StatusOr<Limb3Options> limb =
      ParseLimb3Flags(flags.limb, flags.reach_shaping, "ik solve3");
  if (!limb.ok()) return limb.status();
  options.limb = *std::move(limb);
  options.target = *target;
  options.json = flags.json;
  return options;
}

}  // namespace

Command AddSolve3Command(CLI::App& app) {
  auto flags = std::make_shared<Solve3Flags>();
  CLI::App* solve3 = app.add_subcommand(
      "solve3",
      "Solve one target for a spatial limb with a pole (IkService.Solve3)");
  AddLimb3Flags(solve3, &flags->limb);
  solve3->add_option("--target", flags->target, "Target point, limb units")
      ->type_name("X,Y,Z")
      ->required();
  flags->reach_shaping_options =
      AddReachShapingFlags(solve3, &flags->reach_shaping, "radians");
  // Declared with the planar limb's, refused naming it (ParseLimb3Flags), so
  // not offered in --help.
  solve3->get_option("--limits")->group("");
  AddElbowLimitsFlag(solve3, &flags->reach_shaping,
                     &flags->reach_shaping_options);
  solve3->add_flag("--json", flags->json,
                   "Print the Solve3Response as protobuf canonical JSON");
  AddConnectionFlags(solve3, &flags->connection);
  solve3->footer(kSolve3Footer);

  return {solve3, [flags]() {
            const absl::StatusOr<ConnectionOptions> connection =
                ParseConnectionFlags(flags->connection);
            if (!connection.ok()) return UsageError(connection.status());
            const absl::StatusOr<Solve3CommandOptions> options =
                ParseSolve3Flags(*flags);
            if (!options.ok()) return UsageError(options.status());
            return RunSolve3(*connection, *options, std::cout);
          }};
}

}  // namespace ik::client::cli
