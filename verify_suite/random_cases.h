// Seeded random cases (ik-verify --random): the same seed gives the same
// cases on any platform.
#ifndef IK_VERIFY_SUITE_RANDOM_CASES_H_
#define IK_VERIFY_SUITE_RANDOM_CASES_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "verify_suite/named_case.h"

namespace ik::verify {

// `count` seeded planar cases, each with random limits (any box in
// [-pi, pi]^2), stretch (max_ratio in [1, 1.5]) or soften (in [0, 1]); targets
// from the root out to 1.6 s.
std::vector<NamedCase> RandomReachShapingCases(std::size_t count,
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

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_RANDOM_CASES_H_
