// Case files: reading the cases a user gives ik-verify, and the JSON forms of
// a case and a claim that reports and failure logs write.
//
// Case files (`ik-verify --cases FILE`) are CSV with a header row, or JSONL
// (one JSON object per line). Both use these fields; only upper, lower,
// target_x and target_y are required:
//   name       free text                       default "line N"
//   root_x     root_y                          default 0 0
//   upper      lower                           bone lengths, > 0
//   target_x   target_y
//   bend       positive | negative             default positive
//   tolerance  >= 0, 0 = 1e-9 * (upper+lower)  default 0
//   ref_x      ref_y   reference direction     default 1 0
//   shoulder_min shoulder_max elbow_min elbow_max
//              joint limits, radians (all four or none)   default none
//   stretch_max_ratio  enables stretch, >= 1              default off
//   soften     in [0, 1]                                  default 0
// Numbers are decimal (JSONL: as JSON; CSV: anything strtod reads, including
// hex floats such as 0x1.21p+8 for exact boundary values). Blank lines and
// lines starting with '#' are skipped; unknown JSON fields are ignored, so a
// failure line logged by ikd's shadow verifier is itself a valid case line.
#ifndef IK_VERIFY_SUITE_CASE_FILES_H_
#define IK_VERIFY_SUITE_CASE_FILES_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json_fwd.hpp"
#include "verify/types.h"
#include "verify_suite/named_case.h"

namespace ik::verify {

enum class CaseFormat {
  kAuto,  // JSONL if the first non-blank, non-comment line starts with '{'
  kCsv,
  kJsonl,
};

// Parses a case file's text; every case is validated (ValidateCase).
// INVALID_ARGUMENT names the line and field of the first error.
absl::StatusOr<std::vector<NamedCase>> ParseCases(std::string_view text,
                                                  CaseFormat format);
// Reads and parses `path`; NOT_FOUND if it cannot be read.
absl::StatusOr<std::vector<NamedCase>> LoadCases(const std::string& path);

// The case as a JSONL object (the fields above), and back. Doubles round-trip
// exactly, -0.0 included.
nlohmann::json CaseToJson(const NamedCase& named);
absl::StatusOr<NamedCase> CaseFromJson(const nlohmann::json& object);

// A JSON value for a double that may not be finite (JSON has no NaN): the
// number, or "nan", "inf", "-inf".
nlohmann::json JsonNumber(double v);

// A claim as JSON ({"outcome": ..., "pose": {...}, "miss_distance": ...}),
// for reports and failure logs; NaN and infinities become strings ("nan").
nlohmann::json ClaimToJson(const Claim& claim);

// The spatial and joint-frame forms, as reports and failure logs write them
// (not read back as case files): a Solve3 case ({"root", "upper", "lower",
// "target", "pole", "tolerance"}) and claim; a SolveJoints case under the
// request's own field names (proto JSON's, so it can be sent to ikd as it
// stands) and claim under the response's.
nlohmann::json Vec3ToJson(const Vec3& v);
nlohmann::json Case3ToJson(const Case3& c);
nlohmann::json Claim3ToJson(const Claim3& claim);
nlohmann::json JointsCaseToJson(const JointsCase& c);
nlohmann::json JointsClaimToJson(const JointsClaim& claim);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_CASE_FILES_H_
