#include "client/batch.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "ik/v1/ik.grpc.pb.h"

namespace ik::client {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

// Sends targets[begin, end) and writes their rows; Ok or Failure.
CommandResult SolveChunk(ik::v1::IkService::Stub& stub,
                         const ConnectionOptions& connection,
                         const BatchOptions& options,
                         const std::vector<Point2>& targets, std::size_t begin,
                         std::size_t end, std::ostream& out) {
  ik::v1::SolveBatchRequest request;
  FillLimb(options.limb, request.mutable_limb());
  request.set_bend(options.limb.bend);
  request.set_tolerance(options.limb.tolerance);
  FillReach(options.reach, &request);
  request.mutable_target_x()->Reserve(static_cast<int>(end - begin));
  request.mutable_target_y()->Reserve(static_cast<int>(end - begin));
  for (std::size_t i = begin; i < end; ++i) {
    request.add_target_x(targets[i].x);
    request.add_target_y(targets[i].y);
  }

  grpc::ClientContext context;
  SetDeadline(connection, &context);
  ik::v1::SolveBatchResponse response;
  const grpc::Status status = stub.SolveBatch(&context, request, &response);
  if (!status.ok()) {
    return CommandResult::Failure(RpcFailureMessage("SolveBatch", status));
  }
  const int n = static_cast<int>(end - begin);
  if (response.outcome_size() != n || response.shoulder_angle_size() != n ||
      response.elbow_angle_size() != n || response.miss_distance_size() != n ||
      response.end_x_size() != n || response.end_y_size() != n ||
      (options.reach.stretch && response.stretch_factor_size() != n) ||
      (options.reach.soften != 0.0 && response.soften_distance_size() != n)) {
    return CommandResult::Failure(
        "SolveBatch failed: the answer does not hold exactly " +
        std::to_string(n) + " results");
  }

  std::string text;
  for (int i = 0; i < n; ++i) {
    BatchResultRow row;
    row.target = targets[begin + static_cast<std::size_t>(i)];
    row.outcome = response.outcome(i);
    row.shoulder_angle = response.shoulder_angle(i);
    row.elbow_angle = response.elbow_angle(i);
    row.miss_distance = response.miss_distance(i);
    row.end_x = response.end_x(i);
    row.end_y = response.end_y(i);
    if (options.reach.stretch) row.stretch_factor = response.stretch_factor(i);
    if (options.reach.soften != 0.0) {
      row.soften_distance = response.soften_distance(i);
    }
    text += FormatResultRow(row, options.format);
  }
  out << text;
  return CommandResult::Ok();
}

}  // namespace

CommandResult RunBatch(const ConnectionOptions& connection,
                       const BatchOptions& options, std::istream& stdin_stream,
                       std::ostream& stdout_stream) {
  const bool from_stdin = options.in_path == "-";
  std::ifstream in_file;
  if (!from_stdin) {
    in_file.open(options.in_path);
    if (!in_file) {
      return CommandResult::Usage("--in: cannot open '" + options.in_path +
                                  "': " + ErrnoText());
    }
  }
  const ParseResult<std::vector<Point2>> targets =
      ReadTargets(from_stdin ? stdin_stream : in_file, options.format);
  if (!targets.ok()) {
    return CommandResult::Usage((from_stdin ? "stdin" : options.in_path) +
                                ": " + targets.error);
  }

  const bool to_stdout = options.out_path == "-";
  std::ofstream out_file;
  if (!to_stdout) {
    out_file.open(options.out_path, std::ios::out | std::ios::trunc);
    if (!out_file) {
      return CommandResult::Usage("--out: cannot open '" + options.out_path +
                                  "': " + ErrnoText());
    }
  }
  std::ostream& out = to_stdout ? stdout_stream : out_file;
  if (options.format == BatchFormat::kCsv) {
    out << CsvResultHeader(options.reach.stretch, options.reach.soften != 0.0);
  }

  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  const std::size_t total = targets.value.size();
  const auto chunk =
      static_cast<std::size_t>(std::max<std::int64_t>(options.chunk_size, 1));
  for (std::size_t begin = 0; begin < total; begin += chunk) {
    const std::size_t end = std::min(total, begin + chunk);
    const CommandResult result =
        SolveChunk(*stub, connection, options, targets.value, begin, end, out);
    if (result.code != ExitCode::kOk) {
      out.flush();
      return result;
    }
    if (!out) break;
  }
  out.flush();
  if (!out) {
    return CommandResult::Failure(
        "writing '" + (to_stdout ? std::string("stdout") : options.out_path) +
        "' failed");
  }
  return CommandResult::Ok();
}

}  // namespace ik::client
