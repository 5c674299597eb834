// The flags several subcommands share; see shared_flags.h.
#include "client/cli/shared_flags.h"

#include <utility>

namespace ik::client::cli {

void AddConnectionFlags(CLI::App* command, ConnectionFlags* flags) {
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
      ->add_option("--timeout-seconds", flags->timeout,
                   "Deadline per call, seconds, (0, 86400] (default 10)")
      ->type_name("SECONDS");
  // 0.1.0's name, kept for one release (health probes in deployed manifests
  // pass it); the same string, so not in --help.
  command->add_option("--timeout", flags->timeout)->group("");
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

absl::StatusOr<ConnectionOptions> ParseConnectionFlags(
    const ConnectionFlags& flags) {
  absl::StatusOr<ConnectionOptions> connection =
      ParseConnectionOptions(flags.server, flags.timeout);
  if (!connection.ok()) return connection;
  const absl::StatusOr<LoadBalancing> lb = ParseLoadBalancing("--lb", flags.lb);
  if (!lb.ok()) return lb.status();
  connection->load_balancing = *lb;
  absl::StatusOr<TlsOptions> tls = LoadTlsOptions(flags.tls);
  if (!tls.ok()) return tls.status();
  connection->tls = *std::move(tls);
  return connection;
}

void AddLimbFlags(CLI::App* command, LimbFlags* flags, bool defaults) {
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

void AddLimb3Flags(CLI::App* command, Limb3Flags* flags) {
  command
      ->add_option("--upper", flags->upper,
                   "Upper bone length, root to elbow, > 0")
      ->type_name("LENGTH")
      ->required();
  command
      ->add_option("--lower", flags->lower,
                   "Lower bone length, elbow to end, > 0")
      ->type_name("LENGTH")
      ->required();
  command->add_option("--root", flags->root, "Limb root (default 0,0,0)")
      ->type_name("X,Y,Z");
  command
      ->add_option("--pole", flags->pole,
                   "Pole (hint) point: the elbow bends toward it, in the "
                   "plane through root, target and pole")
      ->type_name("X,Y,Z")
      ->required();
  command
      ->add_option("--tolerance", flags->tolerance,
                   "Reach tolerance, >= 0; 0 = 1e-9*(upper+lower) (default 0)")
      ->type_name("T");
}

absl::StatusOr<Limb3Options> ParseLimb3Flags(
    const Limb3Flags& flags, const ReachShapingFlags& reach_shaping,
    std::string_view command_name) {
  const absl::StatusOr<BoneLengths> lengths =
      ParseBoneLengths(flags.upper, flags.lower);
  if (!lengths.ok()) return lengths.status();
  const absl::StatusOr<Vec3> root = ParseVec3("--root", flags.root);
  if (!root.ok()) return root.status();
  const absl::StatusOr<Vec3> pole = ParseVec3("--pole", flags.pole);
  if (!pole.ok()) return pole.status();
  const absl::StatusOr<double> tolerance =
      ParseFiniteNumber("--tolerance", flags.tolerance);
  if (!tolerance.ok()) return tolerance.status();
  if (reach_shaping.limits_given) {
    return absl::InvalidArgumentError(
        "--limits: planar limbs only (ik batch), not " +
        std::string(command_name) +
        "; --elbow-limits MIN,MAX bounds the spatial bend");
  }
  const absl::StatusOr<ReachShaping> shaping =
      ParseReachShaping(reach_shaping, AngleUnit::kRadians);
  if (!shaping.ok()) return shaping.status();
  Limb3Options limb;
  limb.upper_length = lengths->upper;
  limb.lower_length = lengths->lower;
  limb.root = *root;
  limb.pole = *pole;
  limb.tolerance = *tolerance;
  if (shaping->stretch) limb.stretch_max_ratio = shaping->stretch_max_ratio;
  limb.soften = shaping->soften;
  if (shaping->has_elbow_limits) {
    limb.elbow_limits_rad = {shaping->elbow_min_angle_rad,
                             shaping->elbow_max_angle_rad};
  }
  return limb;
}

ReachShapingCliOptions AddReachShapingFlags(CLI::App* command,
                                            ReachShapingFlags* flags,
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

void AddElbowLimitsFlag(CLI::App* command, ReachShapingFlags* flags,
                        ReachShapingCliOptions* options) {
  options->elbow_limits =
      command
          ->add_option("--elbow-limits", flags->elbow_limits,
                       "Bounds on the interior bend, radians, 0 <= MIN <= "
                       "MAX <= pi (0 = straight, pi = folded); the answer "
                       "keeps within them (LIMITED when no such pose "
                       "reaches)")
          ->type_name("MIN,MAX");
}

void NoteGiven(const ReachShapingCliOptions& options,
               ReachShapingFlags* flags) {
  flags->limits_given = options.limits->count() > 0;
  flags->stretch_given = options.stretch->count() > 0;
  flags->soften_given = options.soften->count() > 0;
  flags->elbow_limits_given =
      options.elbow_limits != nullptr && options.elbow_limits->count() > 0;
}

CommandResult UsageError(const absl::Status& status) {
  return CommandResult::Usage(std::string(status.message()));
}

}  // namespace ik::client::cli
