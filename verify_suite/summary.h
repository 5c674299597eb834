// The summary tables every report shows: by edge class, by case kind, and
// failed checks.
#ifndef IK_VERIFY_SUITE_SUMMARY_H_
#define IK_VERIFY_SUITE_SUMMARY_H_

#include <cstddef>
#include <vector>

#include "verify/geometry.h"
#include "verify_suite/case_result.h"

namespace ik::verify {

// One row of the summary table.
struct ClassSummary {
  EdgeClass edge_class = EdgeClass::kReached;
  std::size_t cases = 0;
  std::size_t passed = 0;
  std::size_t failed = 0;
  // Relative to |root|_1 + s (positions) and to s (miss gaps); see Report.
  double worst_position_error = 0.0;
  double worst_miss_gap = 0.0;
  // Median minimisation time per case, seconds (all paths of the case).
  double median_ceres_seconds = 0.0;
};
// One row per edge class (in EdgeClass order, all six), then the total row
// (its edge_class is meaningless).
std::vector<ClassSummary> Summarize(const std::vector<CaseResult>& results);

// One row of the case-kind table (what the cases exercise; the reports
// call it "feature").
struct CaseKindSummary {
  CaseKind kind = CaseKind::kPlanar;
  std::size_t cases = 0;
  std::size_t passed = 0;
  std::size_t failed = 0;
  // Answers checked (paths answered), and paths left out because they cannot
  // carry the case (SolveBatch with limits/stretch/soften or a reference
  // direction other than +x; SolveJoints paths a server left unimplemented).
  std::size_t answers = 0;
  std::size_t skipped_paths = 0;
  // Cases whose expected outcome is LIMITED (limits and joints).
  std::size_t expected_limited = 0;
};
// One row per case kind (in CaseKind order, all of them), then the total row.
std::vector<CaseKindSummary> SummarizeCaseKinds(
    const std::vector<CaseResult>& results);

// Failed paths per check over the run, indexed by Check (kNumChecks entries).
std::vector<std::size_t> FailedCheckCounts(
    const std::vector<CaseResult>& results);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_SUMMARY_H_
