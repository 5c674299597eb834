// ik-verify's SVG report (--svg): a picture of the workspace.
#ifndef IK_VERIFY_SUITE_SVG_REPORT_H_
#define IK_VERIFY_SUITE_SVG_REPORT_H_

#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "verify_suite/case_result.h"
#include "verify_suite/run_info.h"

namespace ik::verify {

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

#endif  // IK_VERIFY_SUITE_SVG_REPORT_H_
