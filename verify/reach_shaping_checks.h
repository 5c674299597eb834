// The reach-shaping checks: how Verify (verifier.h) judges the options that
// shape a planar answer (ik/reach_shaping.h's joint limits, stretch and soft
// IK). Each reduces to the rigid verification (rigid_verifier.h) of a derived
// case, plus its own named check. Written from the API's contract
// (proto/ik/v1/ik.proto), sharing no code with ik/reach_shaping.h.
//
// Limits (check "limits"). The API's rule: the unlimited answer if its pose
// satisfies the limits; else, for a REACHED target, the mirror pose (other
// bend) as REACHED if it satisfies them; else the limit-respecting pose
// closest to the target, LIMITED. The verifier derives the unlimited
// candidates itself (the rigid optimum's reached pose for the requested bend
// and its mirror image across the root-target line, or the documented closed
// form of the other outcomes) and tests them against the limits with
// kLimitSlackRad; a candidate within limit_decision_band_rad of the slack is
// undecided and either choice passes. A LIMITED claim is proven best-feasible
// by MinimizeInBox (Ceres with parameter bounds, multi-start in the box): the
// claimed pose satisfies the limits and its miss is no worse than the bounded
// optimum + tol. Any other claim must pass the rigid checks for the bend it
// chose (the mirror only when the requested bend's pose is excluded) and
// satisfy the limits. other_pose is not checked with limits.
//
// Stretch (check "stretch"), only when enabled and d - s > tol: the factor
// k = min(d / s, max_ratio), computed here; stretch_factor = k to 4 ulps; the
// pose passes the rigid checks for the limb with both bones scaled by k and
// the case's effective tolerance (which gives REACHED_SINGULAR when
// d <= k s + tol and TOO_FAR with miss d - k s otherwise, both straight at the
// target). Otherwise stretch_factor must be exactly 1.
//
// Soften (check "soften"), when soften > 0: with s = upper + lower,
// da = soften * s and ds = s - da, the softened distance is d for d <= ds and
// ds + da * (1 - exp(-(d - ds) / da)) beyond (computed with expm1); the
// softened target t' lies on the root -> target ray at that distance. The
// pose passes the rigid checks for target t' (outcome = t's outcome),
// miss_distance = |end - target|, soften_distance = d - softened distance (to
// rounding); an end that is not the answer for t' also fails "soften".
// other_pose is not checked with soften. Otherwise soften_distance must be 0.
#ifndef IK_VERIFY_REACH_SHAPING_CHECKS_H_
#define IK_VERIFY_REACH_SHAPING_CHECKS_H_

#include "verify/report.h"
#include "verify/types.h"
#include "verify/verifier_options.h"

namespace ik::verify {

// A pose satisfies the limits when each angle is within its bounds up to
// this many radians (a shoulder of +pi also satisfies a bound of -pi).
inline constexpr double kLimitSlackRad = 1e-12;

// How far (radians, >= 0) the angles lie outside `limits`: the larger of the
// shoulder's and the elbow's distance to their intervals; the shoulder is
// also compared as shoulder +- 2 pi. 0 inside. Finite inputs.
double LimitViolationRad(const JointLimits& limits, double shoulder_rad,
                         double elbow_rad);

// The soft-IK distance (see above), the verifier's own. soften in [0, 1],
// distance >= 0, total_length > 0; soften == 0 returns distance.
double SoftDistance(double soften, double distance, double total_length);

// `rigid` is the validated case without its limits/stretch/soften.
Report VerifyWithLimits(const VerifierOptions& options, const Case& rigid,
                        const JointLimits& limits, const Claim& claim);
Report VerifyWithStretch(const VerifierOptions& options, const Case& rigid,
                         const StretchSpec& stretch, const Claim& claim);
Report VerifyWithSoften(const VerifierOptions& options, const Case& rigid,
                        double soften, const Claim& claim);

// stretch_factor (when carried) exactly 1 and soften_distance (when carried)
// exactly 0: neither feature acted.
void CheckReachShapingOff(const Claim& claim, Report& report);

}  // namespace ik::verify

#endif  // IK_VERIFY_REACH_SHAPING_CHECKS_H_
