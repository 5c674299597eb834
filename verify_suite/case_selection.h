// Which cases an ik-verify run checks, gathered from the catalogues, the
// random generators and a case file into results to answer.
#ifndef IK_VERIFY_SUITE_CASE_SELECTION_H_
#define IK_VERIFY_SUITE_CASE_SELECTION_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "verify_suite/case_result.h"
#include "verify_suite/run_info.h"

namespace ik::verify {

// ik-verify's case flags.
struct CaseSelection {
  // The built-in catalogues: Catalogue(), ReachShapingCatalogue(),
  // Catalogue3(), JointsCatalogue() (--no-catalogue clears it).
  bool catalogues = true;
  // Random cases (--random): random - 2 * (random / 4) planar, random / 4
  // planar with limits, stretch or soften, random / 4 3D; all planar when
  // random_planar_only (--mix planar).
  std::size_t random = 0;
  bool random_planar_only = false;
  std::uint64_t seed = 1;
  // A CSV or JSONL case file (--cases); empty for none.
  std::string case_file;
};

// The selected cases, in that order (catalogues, random, file), as results
// with no answers yet; their counts and the seed go into `info`. The case
// file's error (NOT_FOUND, or INVALID_ARGUMENT naming the line and field) if
// it cannot be loaded. An empty selection gives no results, not an error.
absl::StatusOr<std::vector<CaseResult>> SelectCases(
    const CaseSelection& selection, RunInfo& info);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_CASE_SELECTION_H_
