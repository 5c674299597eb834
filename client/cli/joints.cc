// `ik joints`: its flags, help and handler; see commands.h.
#include "client/joints.h"

#include <iostream>
#include <memory>
#include <string>

#include "client/cli/commands.h"
#include "client/cli/shared_flags.h"

namespace ik::client::cli {
namespace {

constexpr char kJointsFooter[] =
    R"footer(Input (--in): one ik.v1.SolveJointsRequest per line, as protobuf JSON
(lowerCamelCase or the proto's names; unknown keys are refused), e.g.
  {"rootJoint": {"xAxis": {"x": 1}, "yAxis": {"y": 1}, "zAxis": {"z": 1}},
   "elbowJoint": {"xAxis": {"x": 1}, "yAxis": {"y": 1}, "zAxis": {"z": 1},
                  "origin": {"x": 104}},
   "endJoint": {"xAxis": {"x": 1}, "yAxis": {"y": 1}, "zAxis": {"z": 1},
                "origin": {"x": 289}},
   "target": {"x": 150, "y": 160}, "pole": {"y": 100}}
(on one line). Each frame is a joint's model-space matrix: its axes (with
the scale or mirror of its parents) and origin. Blank lines are skipped;
every line is parsed before anything is sent; the values are the server's
to check (its message names the field).
Output (--out): one ik.v1.SolveJointsResponse per line, in input order, as
canonical protobuf JSON with every field: outcome, the root, elbow and end
corrections (unit quaternions x,y,z,w in each joint's local space; apply as
M' = M * R(q)), elbow and end (model space), elbow_angle (radians),
miss_distance, soften_distance and the three corrected frames.
Chains are sent as SolveJointsBatch calls of --chunk-size chains, one at a
time, each with its own --timeout-seconds deadline.

Exit codes:
  0  every chain answered
  1  a call failed ("ik: SolveJointsBatch failed: CODE: message (this call's
     chains[0] is line N)"; the output then holds the answers before it) or
     writing the output failed
  2  usage error, unreadable --in, unwritable --out, or a line that is not
     a SolveJointsRequest (the message names the line); nothing was sent)footer";

// The flags of `ik joints` as typed.
struct JointsFlags {
  ConnectionFlags connection;
  std::string in;
  std::string out = "-";
  std::string chunk = std::to_string(kDefaultJointsChunkSize);
};

absl::StatusOr<JointsCommandOptions> ParseJointsFlags(
    const JointsFlags& flags) {
  JointsCommandOptions options;
  const absl::StatusOr<std::int64_t> chunk = ParseChunkSizeFlag(flags.chunk);
  if (!chunk.ok()) return chunk.status();
  options.chunk_size = *chunk;
  options.in_path = flags.in;
  options.out_path = flags.out;
  return options;
}

}  // namespace

Command AddJointsCommand(CLI::App& app) {
  auto flags = std::make_shared<JointsFlags>();
  CLI::App* joints = app.add_subcommand(
      "joints",
      "Solve skeleton chains given as joint frames (IkService."
      "SolveJointsBatch): JSON lines in, JSON lines out");
  joints
      ->add_option("--in", flags->in,
                   "SolveJointsRequest JSON lines, - for stdin")
      ->type_name("FILE|-")
      ->required();
  joints
      ->add_option("--out", flags->out,
                   "Answers file (created or truncated), - for stdout "
                   "(default -)")
      ->type_name("FILE|-");
  joints
      ->add_option("--chunk-size", flags->chunk,
                   "Chains per SolveJointsBatch call, >= 1, at most the "
                   "server's --max-chains (default 1000)")
      ->type_name("N");
  AddConnectionFlags(joints, &flags->connection);
  joints->footer(kJointsFooter);

  return {joints, [flags]() {
            const absl::StatusOr<ConnectionOptions> connection =
                ParseConnectionFlags(flags->connection);
            if (!connection.ok()) return UsageError(connection.status());
            const absl::StatusOr<JointsCommandOptions> options =
                ParseJointsFlags(*flags);
            if (!options.ok()) return UsageError(options.status());
            return RunJoints(*connection, *options, std::cin, std::cout);
          }};
}

}  // namespace ik::client::cli
