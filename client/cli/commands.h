// The `ik` subcommands, one file each (solve.cc, solve_3d.cc, batch.cc with
// batch3, joints.cc, health.cc, load.cc): every Add*Command declares its CLI11
// subcommand with its flags, help and footer on `app`, and returns the handler
// that turns the parsed flag text into typed options and runs the command.
#ifndef IK_CLIENT_CLI_COMMANDS_H_
#define IK_CLIENT_CLI_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <functional>

#include "client/command_result.h"

namespace ik::client::cli {

// One declared subcommand. `run` is valid while `app` lives and is meant to be
// called once, after app's parse succeeded and `subcommand->parsed()` is true;
// a bad flag value comes back as a usage error (exit 2) naming the flag.
struct Command {
  CLI::App* subcommand = nullptr;
  std::function<CommandResult()> run;
};

// ik solve: IkService.Solve for one planar target.
Command AddSolveCommand(CLI::App& app);
// ik batch: IkService.SolveBatch over a file (with the hidden --3d of 0.1.0,
// what ik batch3 does).
Command AddBatchCommand(CLI::App& app);
// ik health: grpc.health.v1.Health/Check.
Command AddHealthCommand(CLI::App& app);
// ik load: the closed-loop load generator.
Command AddLoadCommand(CLI::App& app);
// ik solve3: IkService.Solve3 for one target of the spatial limb.
Command AddSolve3Command(CLI::App& app);
// ik batch3: IkService.Solve3Batch over a file.
Command AddBatch3Command(CLI::App& app);
// ik joints: IkService.SolveJointsBatch over JSON lines.
Command AddJointsCommand(CLI::App& app);

}  // namespace ik::client::cli

#endif  // IK_CLIENT_CLI_COMMANDS_H_
