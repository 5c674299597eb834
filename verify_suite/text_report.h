// ik-verify's text report (standard output).
#ifndef IK_VERIFY_SUITE_TEXT_REPORT_H_
#define IK_VERIFY_SUITE_TEXT_REPORT_H_

#include <cstddef>
#include <ostream>
#include <vector>

#include "verify_suite/case_result.h"
#include "verify_suite/run_info.h"

namespace ik::verify {

// The summary tables (by edge class, by feature, failed checks), then up to
// `worst` failing cases in full (and the names of up to 100 more), then the
// largest position errors and miss gaps among the passing cases.
void WriteText(std::ostream& out, const RunInfo& info,
               const std::vector<CaseResult>& results, std::size_t worst);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_TEXT_REPORT_H_
