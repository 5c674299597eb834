// What an `ik` command hands back to main: its exit code and message. Parsing
// and other steps below a command report errors as absl::Status /
// absl::StatusOr (the message is the one-line text shown after "ik: ");
// nothing in ik::client throws across a function boundary.
#ifndef IK_CLIENT_COMMAND_RESULT_H_
#define IK_CLIENT_COMMAND_RESULT_H_

#include <string>
#include <utility>

namespace ik::client {

// The process exit codes of `ik` (documented in `ik --help`).
enum class ExitCode : int {
  kOk = 0,          // Success; for `health`, the service is SERVING.
  kFailure = 1,     // An RPC failed, the server is unreachable, output failed,
                    // or a `load` run saw errors.
  kUsage = 2,       // Bad flag or value, unreadable input, malformed input.
  kNotServing = 3,  // `health`: the server answered, but not SERVING.
};

// What a command hands back to main: the exit code and, when not empty, one
// line for stderr (without the "ik: " prefix or a newline).
struct CommandResult {
  ExitCode code = ExitCode::kOk;
  std::string message;

  static CommandResult Ok() { return {}; }
  static CommandResult Failure(std::string message) {
    return {ExitCode::kFailure, std::move(message)};
  }
  static CommandResult Usage(std::string message) {
    return {ExitCode::kUsage, std::move(message)};
  }
};

}  // namespace ik::client

#endif  // IK_CLIENT_COMMAND_RESULT_H_
