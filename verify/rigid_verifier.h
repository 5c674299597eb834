// The rigid verifier: the checks of a planar case without joint limits,
// stretch or soften, the core every other verification reduces to.
//
// Re-derives the answer with Ceres (numerical_ik.h) and the verifier's own
// geometry (geometry.h), and judges the claim against it.
//
// How the expected outcome is derived (each step says where it comes from):
//   at root         d <= tol, from the target (the API defines it so; the
//                   numerical optimum of a target at the root is any folded
//                   pose and says nothing about it).
//   reached or not  numerical: the best miss over all starts <= tol.
//   too far/close   numerical: the optimum's elbow angle, |elbow| < pi/2
//                   (stretched) for too far, near pi (folded) for too close.
//   singular        geometry: min(|d - s|, |d - f|) <= tol, for a reached
//                   target (the optimum reaches the target, so its reach is
//                   d itself: the API writes singularity as a property of d).
//   which boundary  numerical: the optimum's elbow angle, stretched or folded;
//                   geometry (the nearer boundary) when both are within tol,
//                   since then poses of either kind reach.
// The numerical optimum cannot resolve the tolerance boundary itself: its
// miss carries optimiser error of up to ~boundary_resolution * (s + d) above
// the true minimum. Within that band of tol (the catalogue's "beyond by one
// tolerance" and "one ulp past it" cases) the API's table, evaluated exactly as
// written (ClassifyGeometry), decides, and the report says so
// (decided_by_geometry). Everywhere else the two derivations must agree, or the
// check "derivation" fails: the verifier cannot vouch for an answer its own two
// routes disagree on.
#ifndef IK_VERIFY_RIGID_VERIFIER_H_
#define IK_VERIFY_RIGID_VERIFIER_H_

#include "verify/report.h"
#include "verify/types.h"
#include "verify/verifier_options.h"

namespace ik::verify {

// Verifies `claim` as an answer to `c`, ignoring any limits, stretch or
// soften of `c` (the callers strip them; Verify in verifier.h dispatches).
// Never throws; an invalid case fails "case_valid". Thread-safe.
Report VerifyRigid(const VerifierOptions& options, const Case& c,
                   const Claim& claim);

}  // namespace ik::verify

#endif  // IK_VERIFY_RIGID_VERIFIER_H_
