// `ik solve3`: its flags, help and handler; see commands.h.
#include "client/solve_3d.h"

#include <iostream>
#include <memory>
#include <string>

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
  std::string upper;
  std::string lower;
  std::string root = "0,0,0";
  std::string target;
  std::string pole;
  std::string tolerance = "0";
  std::string stretch;
  std::string soften = "0";
  bool json = false;
  CLI::Option* stretch_option = nullptr;
};

absl::StatusOr<Solve3CommandOptions> ParseSolve3Flags(
    const Solve3Flags& flags) {
  Solve3CommandOptions options;
  const absl::StatusOr<BoneLengths> lengths =
      ParseBoneLengths(flags.upper, flags.lower);
  if (!lengths.ok()) return lengths.status();
  const absl::StatusOr<Vec3> root = ParseVec3("--root", flags.root);
  if (!root.ok()) return root.status();
  const absl::StatusOr<Vec3> target = ParseVec3("--target", flags.target);
  if (!target.ok()) return target.status();
  const absl::StatusOr<Vec3> pole = ParseVec3("--pole", flags.pole);
  if (!pole.ok()) return pole.status();
  const absl::StatusOr<double> tolerance =
      ParseFiniteNumber("--tolerance", flags.tolerance);
  if (!tolerance.ok()) return tolerance.status();
  const absl::StatusOr<double> soften =
      ParseFiniteNumber("--soften", flags.soften);
  if (!soften.ok()) return soften.status();
  if (flags.stretch_option->count() > 0) {
    const absl::StatusOr<double> stretch =
        ParseFiniteNumber("--stretch", flags.stretch);
    if (!stretch.ok()) return stretch.status();
    options.limb.stretch_max_ratio = *stretch;
  }
  options.limb.upper_length = lengths->upper;
  options.limb.lower_length = lengths->lower;
  options.limb.root = *root;
  options.limb.pole = *pole;
  options.limb.tolerance = *tolerance;
  options.limb.soften = *soften;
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
  solve3->add_option("--upper", flags->upper, "Upper bone length, > 0")
      ->type_name("LENGTH")
      ->required();
  solve3->add_option("--lower", flags->lower, "Lower bone length, > 0")
      ->type_name("LENGTH")
      ->required();
  solve3->add_option("--root", flags->root, "Limb root (default 0,0,0)")
      ->type_name("X,Y,Z");
  solve3->add_option("--target", flags->target, "Target point, limb units")
      ->type_name("X,Y,Z")
      ->required();
  solve3
      ->add_option("--pole", flags->pole,
                   "Pole (hint) point: the elbow bends toward it, in the "
                   "plane through root, target and pole")
      ->type_name("X,Y,Z")
      ->required();
  solve3
      ->add_option("--tolerance", flags->tolerance,
                   "Reach tolerance, >= 0; 0 = 1e-9*(upper+lower) (default 0)")
      ->type_name("T");
  flags->stretch_option =
      solve3
          ->add_option("--stretch", flags->stretch,
                       "Let both bones stretch by up to this ratio (>= 1) to "
                       "reach a target beyond reach (default off)")
          ->type_name("MAX_RATIO");
  solve3
      ->add_option("--soften", flags->soften,
                   "Soft IK near full extension, in [0, 1]; 0 = off "
                   "(default 0)")
      ->type_name("S");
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
