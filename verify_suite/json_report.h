// ik-verify's JSON report (--json), and the case line both reports print.
#ifndef IK_VERIFY_SUITE_JSON_REPORT_H_
#define IK_VERIFY_SUITE_JSON_REPORT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "nlohmann/json_fwd.hpp"
#include "verify_suite/case_result.h"
#include "verify_suite/run_info.h"

namespace ik::verify {

// Every case with every path's claim, verdict, failures and optimum.
// Streams (constant memory per case). INTERNAL if the file cannot be written.
absl::Status WriteJson(const std::string& path, const RunInfo& info,
                       const std::vector<CaseResult>& results);

// The case as a case-file line (CaseToJson) plus what the run made of it:
// its kind ("feature"), the skipped paths and, for a spatial case, the Solve3
// request ("case3"). A failing case's line is itself a valid case line.
nlohmann::json CaseLineJson(const CaseResult& result);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_JSON_REPORT_H_
