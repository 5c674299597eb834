// The flags several `ik` subcommands share: the connection (--server, --lb,
// --timeout-seconds, --tls*), the planar limb (--upper, --lower, --root,
// --bend, --tolerance), the spatial limb (the same less --bend, with --pole)
// and reach shaping (--limits, --stretch, --soften). Each Add*
// function declares the flags and their help on one subcommand and binds them
// to a struct of text that the command parses after CLI11 is done.
#ifndef IK_CLIENT_CLI_SHARED_FLAGS_H_
#define IK_CLIENT_CLI_SHARED_FLAGS_H_

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/channel.h"
#include "client/command_result.h"
#include "client/options.h"
#include "client/reach_shaping_flags.h"

namespace ik::client::cli {

// The text of --server, --timeout-seconds, --lb and the --tls-* flags.
struct ConnectionFlags {
  std::string server = "127.0.0.1:50051";
  std::string timeout = "10";
  std::string lb = "pick_first";
  TlsFlags tls;
};

// Declares --server, --lb, --timeout-seconds and the --tls* flags on `command`.
void AddConnectionFlags(CLI::App* command, ConnectionFlags* flags);

// --server, --lb, --timeout-seconds and the TLS flags (files read) as
// ConnectionOptions; the error names the flag at fault.
absl::StatusOr<ConnectionOptions> ParseConnectionFlags(
    const ConnectionFlags& flags);

// Declares the planar limb flags on `command`. With `defaults` --upper and
// --lower default to 104 and 185 (ik load); without, they are required.
void AddLimbFlags(CLI::App* command, LimbFlags* flags, bool defaults);

// The CLI11 options of the reach shaping flags, to tell afterwards which
// were given.
struct ReachShapingCliOptions {
  CLI::Option* limits;
  CLI::Option* stretch;
  CLI::Option* soften;
  CLI::Option* elbow_limits = nullptr;  // spatial commands only
};

// Declares --limits, --stretch and --soften on `command`; `limits_unit` names
// the unit of --limits in its help.
ReachShapingCliOptions AddReachShapingFlags(CLI::App* command,
                                            ReachShapingFlags* flags,
                                            const char* limits_unit);

// Declares --elbow-limits (the spatial limb's bend bounds) on `command`, into
// `options`.
void AddElbowLimitsFlag(CLI::App* command, ReachShapingFlags* flags,
                        ReachShapingCliOptions* options);

// Marks in `flags` which reach shaping flags were given.
void NoteGiven(const ReachShapingCliOptions& options, ReachShapingFlags* flags);

// The spatial limb's flags as typed. ik solve3 declares them with
// AddLimb3Flags; ik batch3 shares ik batch's (AddLimbFlags, and --pole) and
// maps them here, so that both parse the spatial limb one way.
struct Limb3Flags {
  std::string upper;
  std::string lower;
  std::string root = "0,0,0";
  std::string pole;
  std::string tolerance = "0";
};

// Declares --upper, --lower and --pole (required), --root and --tolerance on
// `command`.
void AddLimb3Flags(CLI::App* command, Limb3Flags* flags);

// The spatial limb from its flags and the reach shaping flags (NoteGiven
// already applied): --stretch, --soften and --elbow-limits are copied,
// --limits is refused ("--limits: planar limbs only (ik batch), not ik
// batch3; ...", `command_name` being "ik batch3"). The error names the flag
// at fault.
absl::StatusOr<Limb3Options> ParseLimb3Flags(
    const Limb3Flags& flags, const ReachShapingFlags& reach_shaping,
    std::string_view command_name);

// A usage error (exit 2) with the status's message.
CommandResult UsageError(const absl::Status& status);

}  // namespace ik::client::cli

#endif  // IK_CLIENT_CLI_SHARED_FLAGS_H_
