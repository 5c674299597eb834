// The in-process answer source: the analytic library (ik::solver) called
// directly. The only part of ik-verify besides the tests that links the
// solver: it produces the answers to check.
#ifndef IK_VERIFY_SUITE_IN_PROCESS_SOURCE_H_
#define IK_VERIFY_SUITE_IN_PROCESS_SOURCE_H_

#include <memory>

#include "verify/types.h"
#include "verify_suite/answer_source.h"

namespace ik::verify {

// The analytic library, called directly: Solve and SolveBatch paths for
// planar cases (SolveBatch without limits/stretch/soften), Solve3 for
// spatial, SolveJoints for joint frames.
std::unique_ptr<AnswerSource> InProcessSource();
// The analytic library's answer to `c` (SolveTwoBone), as a claim.
Claim AnalyticClaim(const Case& c);
// The analytic library's answer to a spatial case (SolveTwoBone3).
Claim3 AnalyticClaim3(const Case3& c);
// The analytic library's answer to a joint-frame case (SolveTwoBoneJoints;
// the case is not validated by the solver: pass cases ValidateJointsCase
// accepts).
JointsClaim AnalyticClaimJoints(const JointsCase& c);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_IN_PROCESS_SOURCE_H_
