// ik-verify's outputs: the summary table and worst cases (text), every case
// (JSON), and a picture of the workspace (SVG).
#ifndef IK_VERIFY_REPORT_WRITER_H_
#define IK_VERIFY_REPORT_WRITER_H_

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "verify/geometry.h"
#include "verify/suite.h"

namespace ik::verify {

// What was run, for the headers of every output.
struct RunInfo {
  std::string source;  // AnswerSource::Describe()
  // All built-in catalogues: planar, FeatureCatalogue(), Catalogue3().
  std::size_t catalogue_cases = 0;
  std::size_t random_cases = 0;
  std::uint64_t seed = 0;
  std::size_t file_cases = 0;
  std::string engine;
  double answer_seconds = 0.0;  // getting the answers
  double verify_seconds = 0.0;  // verifying them (wall time)
  int verify_threads = 1;       // threads that verified
};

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

// One row of the feature table (what the cases exercise).
struct FeatureSummary {
  Feature feature = Feature::kPlanar;
  std::size_t cases = 0;
  std::size_t passed = 0;
  std::size_t failed = 0;
  // Answers checked (paths answered), and paths left out because they cannot
  // carry the case (SolveBatch with limits/stretch/soften or a reference
  // direction other than +x).
  std::size_t answers = 0;
  std::size_t skipped_paths = 0;
  // Cases whose expected outcome is LIMITED (limits only).
  std::size_t expected_limited = 0;
};
// One row per feature (in Feature order, all seven), then the total row.
std::vector<FeatureSummary> SummarizeFeatures(
    const std::vector<CaseResult>& results);

// The summary tables (by edge class, by feature, failed checks), then up to
// `worst` failing cases in full (and the names of up to 100 more), then the
// largest position errors and miss gaps among the passing cases.
void WriteText(std::ostream& out, const RunInfo& info,
               const std::vector<CaseResult>& results, std::size_t worst);

// Every case with every path's claim, verdict, failures and optimum.
// Streams (constant memory per case). INTERNAL if the file cannot be written.
absl::Status WriteJson(const std::string& path, const RunInfo& info,
                       const std::vector<CaseResult>& results);

// The workspace: one panel per limb (the most used twelve; the rest share a
// panel in units of their total length), each with its annulus and root, the
// targets coloured by edge class (those beyond the view pinned to its edge,
// hollow), failures crossed out in red and labelled. At most
// `max_points_per_panel` passing targets per panel are drawn (evenly
// sampled); failures always are.
absl::Status WriteSvg(const std::string& path, const RunInfo& info,
                      const std::vector<CaseResult>& results,
                      std::size_t max_points_per_panel = 4000);

}  // namespace ik::verify

#endif  // IK_VERIFY_REPORT_WRITER_H_
