// The run's summary tables: by edge class, by case kind, failed checks.
#include "verify_suite/summary.h"

#include <algorithm>
#include <vector>

namespace ik::verify {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

}  // namespace

std::vector<ClassSummary> Summarize(const std::vector<CaseResult>& results) {
  std::vector<ClassSummary> rows(kNumEdgeClasses + 1);
  std::vector<std::vector<double>> times(kNumEdgeClasses + 1);
  for (int k = 0; k < kNumEdgeClasses; ++k) {
    rows[k].edge_class = static_cast<EdgeClass>(k);
  }
  for (const CaseResult& r : results) {
    const int k = static_cast<int>(r.edge_class());
    for (int row : {k, kNumEdgeClasses}) {
      ClassSummary& s = rows[row];
      ++s.cases;
      (r.passed() ? s.passed : s.failed) += 1;
      s.worst_position_error =
          std::max(s.worst_position_error, r.relative_position_error());
      s.worst_miss_gap = std::max(s.worst_miss_gap, r.relative_miss_gap());
      times[row].push_back(r.ceres_seconds());
    }
  }
  for (std::size_t row = 0; row < rows.size(); ++row) {
    rows[row].median_ceres_seconds = Median(times[row]);
  }
  return rows;
}

std::vector<CaseKindSummary> SummarizeCaseKinds(
    const std::vector<CaseResult>& results) {
  std::vector<CaseKindSummary> rows(kNumCaseKinds + 1);
  for (int k = 0; k < kNumCaseKinds; ++k) {
    rows[k].kind = static_cast<CaseKind>(k);
  }
  for (const CaseResult& r : results) {
    const int k = static_cast<int>(r.kind());
    bool limited = false;
    std::size_t answers = 0;
    for (const PathResult& p : r.paths) {
      if (!p.answered) continue;
      ++answers;
      limited = limited || p.report.expected_outcome == Outcome::kLimited;
    }
    for (int row : {k, kNumCaseKinds}) {
      CaseKindSummary& s = rows[row];
      ++s.cases;
      (r.passed() ? s.passed : s.failed) += 1;
      s.answers += answers;
      s.skipped_paths += r.skipped.size();
      s.expected_limited += limited ? 1 : 0;
    }
  }
  return rows;
}

std::vector<std::size_t> FailedCheckCounts(
    const std::vector<CaseResult>& results) {
  std::vector<std::size_t> counts(kNumChecks, 0);
  for (const CaseResult& r : results) {
    for (const PathResult& p : r.paths) {
      if (!p.answered) continue;
      for (int k = 0; k < kNumChecks; ++k) {
        if (p.report.Failed(static_cast<Check>(k))) ++counts[k];
      }
    }
  }
  return counts;
}

}  // namespace ik::verify
