// Which planar cases one SolveBatch call can carry together, for both answer
// sources.
#ifndef IK_VERIFY_SUITE_BATCH_GROUPING_H_
#define IK_VERIFY_SUITE_BATCH_GROUPING_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

#include "verify/types.h"
#include "verify_suite/case_result.h"

namespace ik::verify {

// Cases that one SolveBatch call can carry together: same limb, bend and
// tolerance (keyed on bit patterns, so -0.0 and 0.0 stay apart).
using BatchKey = std::tuple<std::uint64_t, std::uint64_t, std::uint64_t,
                            std::uint64_t, int, std::uint64_t>;

// The batch-compatible planar cases (BatchCompatible in proto_convert.h) by
// batch key, as indices into `results`.
std::map<BatchKey, std::vector<std::size_t>> GroupForBatch(
    const std::vector<CaseResult>& results);

// Records SolveBatch as skipped for the planar cases it cannot carry.
void MarkBatchSkipped(std::vector<CaseResult>& results);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_BATCH_GROUPING_H_
