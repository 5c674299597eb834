// The agreement checks of ik-verify: different paths must give the same
// answer to one case, beyond each answer passing on its own.
#ifndef IK_VERIFY_SUITE_AGREEMENT_H_
#define IK_VERIFY_SUITE_AGREEMENT_H_

#include <string>

#include "verify/types.h"
#include "verify/verifier_options.h"
#include "verify_suite/case_result.h"

namespace ik::verify {

// Why the claims of paths `a` and `b` to the planar case `c` disagree, or
// empty when they agree: outcomes, the sign of the bend, the claimed ends and
// the misses must match to options.rounding_factor's allowance. The angles
// themselves are not compared: each path's pose is verified on its own, and
// near a singular pose two equally right answers differ in angle by rounding
// amplified by ~1 / |sin(elbow)|. Non-finite answers agree here (they fail
// "finite" on their own).
std::string Disagreement(const Case& c, const VerifierOptions& options,
                         const PathResult& a, const PathResult& b);

// As Disagreement, for two answers to a spatial case: outcomes, the claimed
// ends, elbows and misses must match to the rounding allowance (scaled by
// max_ratio when stretch is enabled).
std::string Disagreement3(const Case3& c, const VerifierOptions& options,
                          const PathResult& a, const PathResult& b);

// As Disagreement3, for two answers to a joint-frame case (SolveJoints and
// SolveJointsBatch): outcomes, the claimed ends, elbows and misses must match
// to the rounding allowance of the chain's model-space magnitude.
std::string DisagreementJoints(const JointsCase& c,
                               const VerifierOptions& options,
                               const PathResult& a, const PathResult& b);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_AGREEMENT_H_
