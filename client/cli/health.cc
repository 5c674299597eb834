// `ik health`: its flags, help and handler; see commands.h.
#include "client/health.h"

#include <iostream>
#include <memory>
#include <string>

#include "client/cli/commands.h"
#include "client/cli/shared_flags.h"

namespace ik::client::cli {
namespace {

constexpr char kHealthFooter[] =
    R"(Prints the status on one line: SERVING, NOT_SERVING, UNKNOWN, or
SERVICE_UNKNOWN when the server does not know the service (NOT_FOUND).

Exit codes:
  0  SERVING
  1  the server could not be reached (e.g. UNAVAILABLE, DEADLINE_EXCEEDED) or
     the call failed otherwise: "ik: Health.Check failed: CODE: message"
  2  usage error
  3  the server answered, but not SERVING (NOT_SERVING, UNKNOWN,
     SERVICE_UNKNOWN))";

// The flags of `ik health` as typed.
struct HealthFlags {
  ConnectionFlags connection;
  std::string service = kDefaultHealthService;
};

}  // namespace

Command AddHealthCommand(CLI::App& app) {
  auto flags = std::make_shared<HealthFlags>();
  CLI::App* health = app.add_subcommand(
      "health", "Check the server's health (grpc.health.v1.Health/Check)");
  health
      ->add_option("--service", flags->service,
                   "Service to ask about, \"\" = the whole server "
                   "(default ik.v1.IkService)")
      ->type_name("NAME");
  AddConnectionFlags(health, &flags->connection);
  health->footer(kHealthFooter);

  return {health, [flags]() {
            const absl::StatusOr<ConnectionOptions> connection =
                ParseConnectionFlags(flags->connection);
            if (!connection.ok()) return UsageError(connection.status());
            HealthCommandOptions options;
            options.service = flags->service;
            return RunHealth(*connection, options, std::cout);
          }};
}

}  // namespace ik::client::cli
