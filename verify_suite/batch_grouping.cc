// Batch keys and groups of planar cases.
#include "verify_suite/batch_grouping.h"

#include <bit>

#include "verify_suite/proto_convert.h"

namespace ik::verify {
namespace {

BatchKey KeyOf(const Case& c) {
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  return {bits(c.limb.root.x),       bits(c.limb.root.y),
          bits(c.limb.upper_length), bits(c.limb.lower_length),
          static_cast<int>(c.bend),  bits(c.tolerance)};
}

}  // namespace

std::map<BatchKey, std::vector<std::size_t>> GroupForBatch(
    const std::vector<CaseResult>& results) {
  std::map<BatchKey, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (results[i].planar() && BatchCompatible(results[i].named.c)) {
      groups[KeyOf(results[i].named.c)].push_back(i);
    }
  }
  return groups;
}

void MarkBatchSkipped(std::vector<CaseResult>& results) {
  for (CaseResult& r : results) {
    if (r.planar() && !BatchCompatible(r.named.c)) {
      r.skipped.push_back(Path::kBatch);
    }
  }
}

}  // namespace ik::verify
