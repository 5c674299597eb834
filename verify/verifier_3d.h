// The independent cross-check of a spatial (Solve3) answer.
//
// Verify3 checks the claim in 3D with the verifier's own vector geometry, then
// reduces it to the planar verifier in the bend plane:
//   frame     e1 = unit(target - root); e2 = the unit component of
//             (pole - root) perpendicular to e1 (toward the pole); e3 = e1 x
//             e2. A target at the root (d <= tol) takes e1 = unit(pole - root),
//             the API's "folded along the pole direction".
//   degenerate pole   |component of pole - root perpendicular to e1| <=
//             degenerate_pole_relative * (|pole - root| + s) (the pole on the
//             root-target line, at the root or at the target; for a target at
//             the root: |pole - root| <= that * s): the solver's fallback axis
//             is its own choice, so e2 is taken from the claim (the elbow's
//             offset from the line, else bend_normal x e1) and only lengths,
//             angle, normal consistency and the planar rules are checked.
//   checks    finite; bone_lengths (|elbow - root| = k upper, |end - elbow| =
//             k lower, k the expected stretch factor); pole_plane (elbow and
//             end within rounding of the plane spanned by e1, e2, and the elbow
//             not on the far side of the pole); elbow_angle (in [0, pi] and
//             = atan2(|a x b|, a . b) of the bones a, b); bend_normal (unit to
//             1e-12, = e1 x e2: every documented pose has its end on the
//             root -> target ray, so u = e1 and w = e2); miss_distance (3D).
//   optimality, outcome, closest pose, stretch, soften: the planar verifier on
//             the projection (x along e1, y along e2, the target at (d, 0),
//             the elbow on +y so bend negative, reference direction +x),
//             dropping its checks that the 3D ones replace (finite,
//             angle_range, forward_kinematics, miss_distance, bend,
//             other_pose). The 2-parameter Ceres problem in the plane is the
//             3D problem with the elbow constrained to the pole plane, and
//             loses nothing: the miss depends only on |end - root| and the
//             end's direction, both free within the plane.
//   elbow limits: with elbow_limits the planar verifier's verdict is
//             VerifyWithElbowLimits' (elbow_limit_checks.h), on the same
//             projection: the bend within the limits, LIMITED or a pose
//             moved onto a limit at the nearest limit with the end on the
//             root -> target ray (not judged for a target and pole both at
//             the root), no limit-respecting pose closer (Ceres in the
//             bend-plane box), and the outcome the limits rule gives.
// Outcomes are LIMITED only with elbow_limits.
#ifndef IK_VERIFY_VERIFIER_3D_H_
#define IK_VERIFY_VERIFIER_3D_H_

#include "absl/status/status.h"
#include "verify/types.h"
#include "verify/verifier.h"

namespace ik::verify {

// OK when the spatial case meets the API's preconditions (as ValidateCase:
// lengths finite in (0, 1e300], coordinates and tolerance finite within
// 1e300, tolerance >= 0, stretch and soften as ValidateReachShaping;
// elbow_limits with 0 <= min <= max <= pi, not with stretch or soften).
absl::Status ValidateCase3(const Case3& c);

// Pole within this relative distance of the root-target line counts as
// degenerate (see above).
inline constexpr double kDegeneratePoleRelative = 1e-6;

// Verifies `claim` as an answer to `c`; never throws; same Report as Verify
// (its geometry is the planar projection's).
Report Verify3(const VerifierOptions& options, const Case3& c,
               const Claim3& claim);

}  // namespace ik::verify

#endif  // IK_VERIFY_VERIFIER_3D_H_
