// The elbow-limit checks: how Verify3 (verifier_3d.h) judges a spatial answer
// with elbow_limits, in its bend plane. Written from the API's contract
// (proto/ik/v1/ik.proto HingeLimits), sharing no code with the solver.
//
// Limits (check "limits"). The bend fixes the distance root -> end, so the
// limits [min, max] allow the distances [lo, hi] = [D(max), D(min)], D the
// law of cosines (DistanceAtBend). The API's rule: the pose the outcome
// table gives is kept when its bend is within the limits; else the answer is
// the pose at the nearest limit's bend with the end on the root -> target
// ray (the pole's direction for a target at the root), LIMITED when that
// moves the end farther than tol from the table pose's, else with the
// table's outcome (a target reached exactly at a limit is REACHED). Here,
// with `posed` the table pose's distance root -> end (d reached, s straight,
// f folded, from the unlimited verdict's edge class) and `excess` its
// distance outside [lo, hi] (negative inside):
//   limits       every claim: elbow_angle within [min, max] to
//                kLimitSlackRad. LIMITED, and a table outcome whose pose
//                was moved (excess beyond the decision band, or within it
//                a bend at a limit that fails the unlimited verdict's pose
//                rules): the bend within kLimitSlackRad of the nearest
//                limit (min when posed > hi, max when posed < lo, either
//                within the decision band) and, where the case fixes the
//                ray, the end on it (|y| and -x at most the rounding
//                allowance in the plane, x toward the target).
//   outcome      LIMITED required when excess > tol, or for a reached
//                table outcome when the limits' closest miss
//                max(0, lo - d, d - hi) > tol (a reached answer must hit
//                the target); allowed when either is within the decision
//                band of it; otherwise the table's outcome, as the unlimited
//                verdict judges it.
//   optimality   LIMITED and moved: the miss no worse than the best
//                limit-respecting pose MinimizeInBox finds (the bend-plane
//                box: shoulder free, planar elbow in [-max, -min]) + tol
//                (2 tol for a target at the root, whose end follows the
//                pole). The table pose: as the unlimited verdict.
//   reached_miss a moved REACHED or REACHED_SINGULAR answer: miss <= tol +
//                rounding (the unlimited verdict's rounding-level REACHED
//                rule and its closest_pose rules judge only the table pose).
// The decision band, in distance, is the rounding allowance plus
// min(upper, lower) * (kLimitSlackRad + limit_decision_band_rad), the most
// a bend within the limits' slack moves the end.
#ifndef IK_VERIFY_ELBOW_LIMIT_CHECKS_H_
#define IK_VERIFY_ELBOW_LIMIT_CHECKS_H_

#include "verify/report.h"
#include "verify/types.h"
#include "verify/verifier_options.h"

namespace ik::verify {

// The hinge limits as joint limits of the bend plane, whose elbow is on +y
// (planar elbow angle = -bend): shoulder [-pi, pi], elbow [-max, -min].
JointLimits BendPlaneLimits(const HingeLimits& limits);

// Judges the bend-plane projection `claim` of a spatial answer to `plane`
// (the validated planar case: root at the origin, no limits, stretch or
// soften) under `limits`; `bend_rad` is the answer's elbow_angle_rad, and
// `ray_known` is false when the case leaves the end's direction to the
// solver (a target and a pole both at the root). The report is the
// unlimited verdict's, with the failures above in place of its pose rules.
Report VerifyWithElbowLimits(const VerifierOptions& options, const Case& plane,
                             const HingeLimits& limits, const Claim& claim,
                             double bend_rad, bool ray_known);

}  // namespace ik::verify

#endif  // IK_VERIFY_ELBOW_LIMIT_CHECKS_H_
