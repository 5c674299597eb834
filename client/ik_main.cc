// ik: the command-line client of ikd. This file only assembles the
// subcommands (client/cli/, one file each), parses the command line and maps
// the command's result to the exit code.
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "client/cli/commands.h"
#include "client/command_result.h"
#include "common/allocator_tuning.h"
#include "common/version.h"

namespace {

using ik::client::CommandResult;
using ik::client::cli::Command;

constexpr char kDescription[] =
    "ik: command-line client of ikd, the two-bone inverse kinematics gRPC "
    "service.\nLengths and positions share one unit of your choosing; "
    "angles are radians,\ncounter-clockwise positive (solve --degrees "
    "prints degrees).";

constexpr char kFooter[] =
    R"(Every command takes --server HOST:PORT (default 127.0.0.1:50051) and
--timeout-seconds SECONDS (deadline per call, default 10), and for a TLS server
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
     malformed batch or joints input; nothing was sent
  3  health only: the server answered, but not SERVING (NOT_SERVING,
     UNKNOWN, or SERVICE_UNKNOWN for a service it does not know))";

// Width of the flag column in every help text.
constexpr std::size_t kHelpColumnWidth = 30;

// Prints the result's message (if any) and returns its exit code.
int Finish(const CommandResult& result) {
  if (!result.message.empty()) std::cerr << "ik: " << result.message << "\n";
  return static_cast<int>(result.code);
}

int UsageError(const std::string& message) {
  return Finish(CommandResult::Usage(message));
}

bool IsCommand(const std::vector<Command>& commands, const std::string& name) {
  for (const Command& command : commands) {
    if (command.subcommand->get_name() == name) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  ik::TuneAllocatorForLargeMessages();
  CLI::App app{kDescription, "ik"};
  app.set_version_flag("--version", std::string("ik ") + ik::kVersion);
  app.require_subcommand(1);
  app.footer(kFooter);
  app.get_formatter()->column_width(kHelpColumnWidth);

  // In the order `ik --help` lists them.
  const std::vector<Command> commands = {
      ik::client::cli::AddSolveCommand(app),
      ik::client::cli::AddBatchCommand(app),
      ik::client::cli::AddHealthCommand(app),
      ik::client::cli::AddLoadCommand(app),
      ik::client::cli::AddSolve3Command(app),
      ik::client::cli::AddBatch3Command(app),
      ik::client::cli::AddJointsCommand(app)};

  // CLI11 would only say "A subcommand is required" for a mistyped command.
  const std::string first = argc > 1 ? argv[1] : "-";
  if (first.empty() || (first[0] != '-' && !IsCommand(commands, first))) {
    std::string names;
    for (std::size_t i = 0; i < commands.size(); ++i) {
      if (i > 0) names += i + 1 == commands.size() ? " or " : ", ";
      names += commands[i].subcommand->get_name();
    }
    return UsageError(std::string("unknown command '") + argv[1] +
                      "', expected " + names + " (see ik --help)");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::string where = "ik";
    for (const CLI::App* command : app.get_subcommands()) {
      where += " " + command->get_name();
    }
    return UsageError(std::string(e.what()) + " (see " + where + " --help)");
  }
  for (const Command& command : commands) {
    if (command.subcommand->parsed()) return Finish(command.run());
  }
  return UsageError("no command given (see ik --help)");
}
