// Cases to verify: the built-in catalogue of named edge cases, seeded random
// cases, and user case files.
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
#ifndef IK_VERIFY_CASES_H_
#define IK_VERIFY_CASES_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "nlohmann/json_fwd.hpp"
#include "verify/types.h"

namespace ik::verify {

struct NamedCase {
  std::string name;
  Case c;
};

// The named edge cases every run checks (see cases.cc for the list): the
// classic 104/185/225 triangle, exactly stretched and folded targets, targets
// one tolerance and one ulp either side of every boundary, far beyond, too
// close, at the root, equal and very unequal bones, tiny and huge limbs near
// and far from the origin, every quadrant and -0.0 coordinates.
std::vector<NamedCase> Catalogue();

// The named edge cases of joint limits, stretch and soften: limits
// that exclude both bends, allow only the mirror, touch the solution exactly
// (elbow and shoulder), with the target at the root, too far and too close
// with the closest pose excluded, a single-pose box, a shoulder bound at -pi;
// stretch within, at exactly and beyond max_ratio, not needed, ratio 1,
// disabled; soften near and at full extension, soften = 1 (also at the root
// and into the hole), inactive below ds, too far. Not part of Catalogue():
// they need a solver that implements the features.
std::vector<NamedCase> FeatureCatalogue();

struct NamedCase3 {
  std::string name;
  Case3 c;
};

// The spatial edge cases: reached, too far, too close, exactly stretched and
// folded, target at the root, the pole on the line (ahead and behind), at the
// root, at the target, at the root with the target, just off the line, a far
// root, stretch within / at exactly / beyond max_ratio, soften.
std::vector<NamedCase3> Catalogue3();

// `count` seeded planar cases, each with random limits (any box in
// [-pi, pi]^2), stretch (max_ratio in [1, 1.5]) or soften (in [0, 1]); targets
// from the root out to 1.6 s.
std::vector<NamedCase> RandomFeatureCases(std::size_t count,
                                          std::uint64_t seed);
// `count` seeded spatial cases: targets in every direction out to 1.6 s,
// poles in every direction, a third with stretch, a third with soften.
std::vector<NamedCase3> RandomCases3(std::size_t count, std::uint64_t seed);

// `count` cases from `seed` (same seed, same cases, on any platform): a few
// limbs of very different sizes and shapes, each with targets inside the
// annulus, beyond it, in its hole, on both boundaries (within a few
// tolerances, and at exactly one tolerance and one ulp past it) and near the
// root.
std::vector<NamedCase> RandomCases(std::size_t count, std::uint64_t seed);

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

// A claim as JSON ({"outcome": ..., "pose": {...}, "miss_distance": ...}),
// for reports and failure logs; NaN and infinities become strings ("nan").
nlohmann::json ClaimToJson(const Claim& claim);

}  // namespace ik::verify

#endif  // IK_VERIFY_CASES_H_
