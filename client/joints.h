// `ik joints`: skeleton chains through IkService.SolveJointsBatch, as JSON
// lines in and out, for engines and rigs that keep their poses as JSON.
#ifndef IK_CLIENT_JOINTS_H_
#define IK_CLIENT_JOINTS_H_

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/channel.h"
#include "client/command_result.h"
#include "ik/v1/ik.pb.h"

namespace ik::client {

// Chains per SolveJointsBatch call unless --chunk-size says otherwise: a
// whole rig in one call, well under the server's default --max-batch.
inline constexpr std::int64_t kDefaultJointsChunkSize = 1000;

// What `ik joints` reads, sends and writes.
struct JointsCommandOptions {
  std::string in_path;         // "-" reads `stdin_stream`.
  std::string out_path = "-";  // "-" writes `stdout_stream`.
  std::int64_t chunk_size = kDefaultJointsChunkSize;  // Chains per call, >= 1.
};

// One chain of the input and the line it came from (1-based).
struct JointsInputLine {
  int line = 0;
  ik::v1::SolveJointsRequest request;
};

// Reads one SolveJointsRequest per line, as protobuf JSON (lowerCamelCase or
// the proto's field names; unknown keys refused). Blank lines are skipped.
// InvalidArgument on the first line that does not parse: "line 3: not a JSON
// ik.v1.SolveJointsRequest: <the parser's reason>". Field values are the
// server's to check (its INVALID_ARGUMENT names the field).
absl::StatusOr<std::vector<JointsInputLine>> ReadJointsRequests(
    std::istream& in);

// One SolveJointsResponse as one line of canonical protobuf JSON, every
// field printed (zeros included), with the trailing newline.
std::string FormatJointsAnswer(const ik::v1::SolveJointsResponse& answer);

// Reads and checks every line first, then sends the chains in order as
// SolveJointsBatch calls of at most chunk_size chains (each with its own
// deadline) and writes one answer line per chain, in input order. Returns
// Ok; Usage when the input cannot be opened or a line does not parse (then
// nothing is sent) or the output cannot be opened; Failure when a call fails
// ("SolveJointsBatch failed: CODE: message (this call's chains[0] is line
// N)"; the output then holds the answers of the calls before it) or writing
// fails.
CommandResult RunJoints(const ConnectionOptions& connection,
                        const JointsCommandOptions& options,
                        std::istream& stdin_stream,
                        std::ostream& stdout_stream);

}  // namespace ik::client

#endif  // IK_CLIENT_JOINTS_H_
