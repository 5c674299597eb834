// The independent cross-check of a planar IK answer.
//
// Given a case (limb, target, bend, tolerance, optional joint limits, stretch
// or soften) and a claimed answer (outcome, pose, miss_distance as the API
// returns them), says whether the claim is right, naming every check it
// fails, and which edge case the target is. Verify dispatches: a case without
// limits, stretch or soften goes to the rigid verifier (rigid_verifier.h),
// the others to the reach-shaping checks (reach_shaping_checks.h), which
// reduce them to rigid verifications of derived cases. Shares no code with
// the analytic solver.
//
// Example:
//   ik::verify::Report r = ik::verify::Verify({}, c, claim);
//   if (!r.passed()) LOG(ERROR) << r.FullReport();
#ifndef IK_VERIFY_VERIFIER_H_
#define IK_VERIFY_VERIFIER_H_

#include "verify/report.h"
#include "verify/types.h"
#include "verify/verifier_options.h"

namespace ik::verify {

// Verifies `claim` as an answer to `c`. Cases with limits, stretch or soften
// are judged as reach_shaping_checks.h describes. Never throws for any input
// (NaN, infinities, an invalid case: those fail a named check); the only cost
// is the minimisation (~1 us per start with the default engine, 1-10 starts).
// Thread-safe: no shared state.
Report Verify(const VerifierOptions& options, const Case& c,
              const Claim& claim);

}  // namespace ik::verify

#endif  // IK_VERIFY_VERIFIER_H_
