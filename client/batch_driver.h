// The file handling of `ik batch` and `ik batch3`: opens --in and --out
// ("-" = stdin / stdout), reads every target, writes the header, and sends
// the targets in chunks, writing each chunk's rows before the next is sent.
#ifndef IK_CLIENT_BATCH_DRIVER_H_
#define IK_CLIENT_BATCH_DRIVER_H_

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "client/command_result.h"
#include "client/options.h"

namespace ik::client {

struct BatchFiles {
  std::string in_path;          // "-" = stdin
  std::string out_path;         // "-" = stdout
  std::int64_t chunk_size = 1;  // targets per call; values < 1 count as 1
  std::string header;           // written first ("" for none)
};

// `read(std::istream&)` returns absl::StatusOr<std::vector<Target>>;
// `solve_chunk(targets, begin, end, out)` sends targets[begin, end) and
// writes their rows, returning Ok or the failure to stop with.
// Usage errors (exit 2): an unopenable --in or --out, unparsable targets
// (the message names the file or stdin). Failure (exit 1): a chunk's
// failure, or a write error on the output. Rows of the chunks answered
// before a failure stay written.
template <typename ReadFn, typename ChunkFn>
CommandResult RunBatchFiles(const BatchFiles& files, std::istream& stdin_stream,
                            std::ostream& stdout_stream, ReadFn read,
                            ChunkFn solve_chunk) {
  const bool from_stdin = files.in_path == "-";
  std::ifstream in_file;
  if (!from_stdin) {
    in_file.open(files.in_path);
    if (!in_file) {
      return CommandResult::Usage("--in: cannot open '" + files.in_path +
                                  "': " + std::strerror(errno));
    }
  }
  const auto targets = read(from_stdin ? stdin_stream : in_file);
  if (!targets.ok()) {
    return CommandResult::Usage((from_stdin ? "stdin" : files.in_path) + ": " +
                                std::string(targets.status().message()));
  }
  const bool to_stdout = files.out_path == "-";
  std::ofstream out_file;
  if (!to_stdout) {
    out_file.open(files.out_path, std::ios::out | std::ios::trunc);
    if (!out_file) {
      return CommandResult::Usage("--out: cannot open '" + files.out_path +
                                  "': " + std::strerror(errno));
    }
  }
  std::ostream& out = to_stdout ? stdout_stream : out_file;
  out << files.header;
  const std::size_t total = targets->size();
  const auto chunk =
      static_cast<std::size_t>(std::max<std::int64_t>(files.chunk_size, 1));
  for (std::size_t begin = 0; begin < total; begin += chunk) {
    const std::size_t end = std::min(total, begin + chunk);
    const CommandResult result = solve_chunk(*targets, begin, end, out);
    if (result.code != ExitCode::kOk) {
      out.flush();
      return result;
    }
    if (!out) break;
  }
  out.flush();
  if (!out) {
    return CommandResult::Failure(
        "writing '" + (to_stdout ? std::string("stdout") : files.out_path) +
        "' failed");
  }
  return CommandResult::Ok();
}

}  // namespace ik::client

#endif  // IK_CLIENT_BATCH_DRIVER_H_
