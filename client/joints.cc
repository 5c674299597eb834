// `ik joints`; see joints.h.
#include "client/joints.h"

#include <algorithm>
#include <string>

#include "client/batch_driver.h"
#include "google/protobuf/util/json_util.h"
#include "ik/v1/ik.grpc.pb.h"

namespace ik::client {
namespace {

bool IsBlank(const std::string& line) {
  return std::all_of(line.begin(), line.end(), [](unsigned char c) {
    return c == ' ' || c == '\t' || c == '\r';
  });
}

// The parser's reason on one line, without its trailing caret line.
std::string OneLine(std::string reason) {
  std::replace(reason.begin(), reason.end(), '\n', ' ');
  while (!reason.empty() && (reason.back() == ' ' || reason.back() == '^')) {
    reason.pop_back();
  }
  return reason;
}

// Sends chains[begin, end) as one SolveJointsBatch call and writes their
// answers; Ok or Failure.
CommandResult SolveChunk(ik::v1::IkService::Stub& stub,
                         const ConnectionOptions& connection,
                         const std::vector<JointsInputLine>& chains,
                         std::size_t begin, std::size_t end,
                         std::ostream& out) {
  ik::v1::SolveJointsBatchRequest request;
  for (std::size_t i = begin; i < end; ++i) {
    *request.add_chains() = chains[i].request;
  }
  grpc::ClientContext context;
  SetDeadline(connection, &context);
  ik::v1::SolveJointsBatchResponse response;
  const grpc::Status status =
      stub.SolveJointsBatch(&context, request, &response);
  if (!status.ok()) {
    return CommandResult::Failure(
        RpcFailureMessage("SolveJointsBatch", status) +
        " (this call's chains[0] is line " +
        std::to_string(chains[begin].line) + ")");
  }
  if (static_cast<std::size_t>(response.chains_size()) != end - begin) {
    return CommandResult::Failure("SolveJointsBatch failed: the answer holds " +
                                  std::to_string(response.chains_size()) +
                                  " chains, not " +
                                  std::to_string(end - begin));
  }
  std::string text;
  for (const ik::v1::SolveJointsResponse& answer : response.chains()) {
    text += FormatJointsAnswer(answer);
  }
  out << text;
  return CommandResult::Ok();
}

}  // namespace

absl::StatusOr<std::vector<JointsInputLine>> ReadJointsRequests(
    std::istream& in) {
  std::vector<JointsInputLine> chains;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (IsBlank(line)) continue;
    JointsInputLine chain;
    chain.line = number;
    const auto parsed = google::protobuf::util::JsonStringToMessage(
        line, &chain.request, google::protobuf::util::JsonParseOptions());
    if (!parsed.ok()) {
      return absl::InvalidArgumentError(
          "line " + std::to_string(number) +
          ": not a JSON ik.v1.SolveJointsRequest: " +
          OneLine(std::string(parsed.message())));
    }
    chains.push_back(std::move(chain));
  }
  if (in.bad()) return absl::DataLossError("reading failed");
  return chains;
}

std::string FormatJointsAnswer(const ik::v1::SolveJointsResponse& answer) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string json;
  // Cannot fail for ik.v1 messages (no Any, no strings).
  (void)google::protobuf::util::MessageToJsonString(answer, &json, options);
  json.push_back('\n');
  return json;
}

CommandResult RunJoints(const ConnectionOptions& connection,
                        const JointsCommandOptions& options,
                        std::istream& stdin_stream,
                        std::ostream& stdout_stream) {
  const BatchFiles files{options.in_path, options.out_path, options.chunk_size,
                         ""};
  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  return RunBatchFiles(
      files, stdin_stream, stdout_stream, ReadJointsRequests,
      [&](const std::vector<JointsInputLine>& chains, std::size_t begin,
          std::size_t end, std::ostream& out) {
        return SolveChunk(*stub, connection, chains, begin, end, out);
      });
}

}  // namespace ik::client
