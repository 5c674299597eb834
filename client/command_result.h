// Errors as values for the `ik` client: exit codes, command results and
// parse results. Nothing in ik::client throws across a function boundary.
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

// A parsed value, or a one-line error (non-empty exactly when parsing failed;
// `value` is then value-initialised and meaningless).
template <typename T>
struct ParseResult {
  T value{};
  std::string error;

  ParseResult() = default;
  ParseResult(T parsed)
      : value(std::move(parsed)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return error.empty(); }
  static ParseResult Error(std::string message) {
    ParseResult r;
    r.error = std::move(message);
    return r;
  }
};

}  // namespace ik::client

#endif  // IK_CLIENT_COMMAND_RESULT_H_
