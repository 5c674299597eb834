// Output formatting for `ik`: numbers, outcomes, Solve answers and JSON.
#ifndef IK_CLIENT_FORMAT_H_
#define IK_CLIENT_FORMAT_H_

#include <google/protobuf/message.h>

#include <ostream>
#include <string>

#include "absl/status/statusor.h"
#include "client/command_result.h"
#include "ik/v1/ik.pb.h"

namespace ik::client {

// The shortest text that reads back as exactly `value` ("0.1", "225",
// "-0.95019...", "1e-300"); "nan"/"inf"/"-inf" for non-finite values.
std::string FormatNumber(double value);

// The enum name of `outcome`, e.g. "REACHED"; the number for unknown values.
std::string OutcomeName(int outcome);

// The unit an angle is shown in.
enum class AngleUnit { kRadians, kDegrees };

// Converts every angle in `response` (shoulder_angle and elbow_angle of pose
// and, when present, other_pose) from radians to degrees.
void ConvertAnglesToDegrees(ik::v1::SolveResponse* response);

// Optional lines of FormatSolveText: shown when the request enabled them.
struct ShownFields {
  bool stretch_factor = false;
  bool soften_distance = false;
};

// A readable multi-line answer (ends with '\n'): outcome, the pose's angles
// labelled with `unit` (the angles must already be in that unit), elbow and
// end positions, miss distance, stretch_factor and soften_distance when
// `shown` says so, and the other pose when present.
std::string FormatSolveText(const ik::v1::SolveResponse& response,
                            AngleUnit unit, ShownFields shown = {});

// Protobuf's canonical JSON of `message` (e.g. a SolveResponse), printing
// primitive fields even when zero, followed by '\n'. Error: Internal
// "JSON output failed: <the serializer's message>".
absl::StatusOr<std::string> FormatJson(
    const google::protobuf::Message& message);

// Writes one answer to `out` and flushes: FormatJson(response) when `json`,
// else `text`. Returns Ok, or Failure with the JSON error or "writing the
// answer failed".
CommandResult WriteAnswer(const google::protobuf::Message& response, bool json,
                          const std::string& text, std::ostream& out);

}  // namespace ik::client

#endif  // IK_CLIENT_FORMAT_H_
