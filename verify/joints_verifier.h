// The independent cross-check of a joint-frame (SolveJoints) answer.
//
// VerifyJoints applies the claimed corrections to the case's frames itself
// (with Eigen, as a skeleton composes joints: a joint's model matrix M
// becomes M * R(q), R the Hamilton active rotation, and descendants keep
// their local transforms) and judges the result against the contract, with
// its own numerical optimum (Ceres) for the reach. Nothing here knows the
// solver's closed form.
//
// Root coordinates: p_root = A^-1 (p - o), A and o the root joint's linear
// part and origin before the corrections. The reach, the tolerance, soften,
// the limits, the outcome, the pole side, the twist and elbow_angle are
// judged there; frames, elbow, end and miss_distance in model space. There
// the chain is root (the origin) -> elbow e -> end n, L = A^-1 B the elbow
// joint's linear part (B its model one), the hinge axis a = unit(L unit(h))
// (h the case's elbow_axis), and u = unit(target) for a target off the root.
//
// Checks (Report::failures names the failed ones):
//   case_valid   the case meets the API's preconditions (ValidateJointsCase).
//   finite       no NaN or infinity in the claim.
//   quaternion   each correction unit to kQuaternionTolerance, w >= 0 (at
//                w = 0 the first non-zero of x, y, z positive).
//   frames       the three returned frames, elbow and end equal the claimed
//                corrections applied to the case's frames, to
//                kJointsRelativeTolerance of their magnitude times the root
//                joint's condition number.
//   miss_distance  = |end - target| of the recomputed end.
//   elbow_angle  in [0, pi] and = the angle between the recomputed bones in
//                root coordinates, to kJointsAngleTolerance.
//   hinge_axis   the elbow correction's vector part parallel to unit(h) (a
//                turn about the hinge only, to kQuaternionTolerance), and the
//                full-weight pose on the opening branch:
//                a . ((root - e') x (n' - e')) >= -slack, e' and n' before the
//                root's turn (a positive hinge turn opens the elbow).
//   weight       weight 0: every correction the identity. 0 < weight < 1:
//                the claimed corrections are the normalised linear
//                interpolation from the identity by `weight` of some unit
//                corrections with w >= 0, which the verifier reconstructs
//                (the full-weight ones) and judges below; the checks on the
//                full-weight pose are skipped below kMinReconstructWeight and
//                their allowances grow as 1 / weight.
//   outcome      = the verifier's own outcome table (below), in root
//                coordinates; within kJointsDecisionRelative * (size + d) of
//                a boundary either neighbour passes.
//   optimality   the full-weight end's miss (to the aimed target) is no
//                worse than the verifier's optimum + slack: without limits
//                Ceres' optimum over the hinge turn and a free root rotation
//                (4 parameters, multi-start, one start at the claim); with
//                limits |aim - clamp(aim, range)|, range the hinge's reach
//                met with the limits' (below).
//   reached_miss REACHED and REACHED_SINGULAR: that miss <= tolerance.
//   closest_pose the full-weight end on the root -> target ray, at the
//                expected reach; TARGET_AT_ROOT: the end at d_min from the
//                root and the upper bone toward the pole (a pole off the
//                root).
//   limits       with elbow_limits, the full-weight bend within them (to
//                kJointsAngleTolerance); LIMITED: the bend at a limit, or,
//                when the limits admit no reachable bend, the reach at the
//                hinge's d_min or d_max.
//   pole_plane   off the root, a pole off the line (its sine from u above
//                kPoleLineSine * kPoleRuleMargin): the elbow's offset from
//                the root -> target
//                line points along w = the pole's offset from the line
//                turned by twist_angle right-handed about u; a straight or
//                folded pose (the elbow within kStraightSine of the line)
//                has unit(a' x u) = w instead, a' the turned hinge axis. A
//                degenerate pole (sine at most kPoleLineSine /
//                kPoleRuleMargin, or at the root; between the two bands the
//                rule is not judged): the root's correction is the twist
//                about u
//                times the smallest rotation taking the end (after the
//                elbow's turn) onto u (unless that is within
//                kHalfTurnMargin of a half turn).
//   soften       soften_distance = d - aim, to rounding (0 without soften).
//   end_rotation no end_rotation: end correction the identity. Otherwise the
//                end correction is the shortest-arc interpolation by
//                weight * end_rotation_weight from the identity toward
//                R^-1 G (R the end joint's rotation factor after the root and
//                elbow corrections, by SVD, negated under a mirror; G the
//                normalised end_rotation), to kEndRotationTolerance rad; at
//                full end weight the corrected end's rotation factor is G.
//
// The outcome table, on the hinge's own reach [d_min, d_max] (found by Ceres:
// the same 4-parameter problem toward a target at the root and toward one
// 2 * size away), d = |target|, tol the tolerance, aim = d or the softened
// distance (SoftDistance with total length d_max): TARGET_AT_ROOT d <= tol;
// TOO_FAR aim > d_max + tol; TOO_CLOSE aim < d_min - tol; REACHED_SINGULAR
// |aim - d_max| <= tol or |aim - d_min| <= tol (the nearer is the pose);
// REACHED otherwise (the pose at aim). Limits: the bend b and the reach are
// tied by |end|^2 = upper^2 + lower^2 + 2 upper lower cos b whatever the
// axis, so the limits are a reach range [D(max), D(min)], met with
// [d_min, d_max] (disjoint: the nearer hinge extreme); LIMITED when clamping
// the table's reach into it moves it by more than tol.
#ifndef IK_VERIFY_JOINTS_VERIFIER_H_
#define IK_VERIFY_JOINTS_VERIFIER_H_

#include "absl/status/status.h"
#include "verify/report.h"
#include "verify/types.h"
#include "verify/verifier_options.h"

namespace ik::verify {

// Case validity (the API's preconditions, as the contract states them): a
// frame is invertible when the determinant of its unit axes exceeds
// kJointsFrameSingularity in magnitude; the elbow frame in root coordinates
// is a rotation times a positive uniform scale when every entry of
// L^T L - k I is within kJointsRigidityTolerance * k (k = trace / 3) and
// det L > 0 (end_rotation needs the same of end_joint's model frame, any
// sign); the hinge axis is parallel to a bone when the sine between them is
// at most kHingeParallelSine.
inline constexpr double kJointsFrameSingularity = 1e-12;
inline constexpr double kJointsRigidityTolerance = 1e-6;
inline constexpr double kHingeParallelSine = 1e-6;

// Unit length, identity and hinge-only tests of the quaternions.
inline constexpr double kQuaternionTolerance = 1e-12;
// Positions and frames, relative to the chain's magnitude (|root origin|_inf
// + upper + lower, model units) times the root's condition number; the
// full-weight pose's positions in root coordinates relative to upper + lower
// likewise. Divided by the weight for the reconstructed full-weight pose.
inline constexpr double kJointsRelativeTolerance = 1e-9;
// Angles (elbow_angle, limits, the pole side's direction), radians.
inline constexpr double kJointsAngleTolerance = 1e-9;
// The end correction against the verifier's, radians.
inline constexpr double kEndRotationTolerance = 1e-9;
// The degenerate-pole rule's threshold (the sine of the angle between the
// pole's and the target's directions from the root), and how far from it
// (a factor either way) the verifier leaves the rule undecided.
inline constexpr double kPoleLineSine = 1e-6;
inline constexpr double kPoleRuleMargin = 10.0;
// A pose is straight or folded when the elbow's sine from the root -> end
// line is at most kPoleLineSine / kPoleRuleMargin, bent when it exceeds
// kPoleLineSine * kPoleRuleMargin; between, the side is not judged.
inline constexpr double kStraightSine = kPoleLineSine / kPoleRuleMargin;
// The degenerate pole's smallest rotation is not judged within this angle
// (radians) of a half turn, where it is not unique.
inline constexpr double kHalfTurnMargin = 1e-5;
// Below this weight the full-weight corrections are not reconstructed.
inline constexpr double kMinReconstructWeight = 1e-2;
// The outcome's decision band, relative to upper + lower + d.
inline constexpr double kJointsDecisionRelative = 1e-10;

// OK when the case meets the API's preconditions (above; every value finite
// with magnitude <= 1e300, bones of non-zero length, weights and soften in
// [0, 1], tolerance >= 0, limits in order within [0, pi] and not with soften,
// end_rotation non-zero); INVALID_ARGUMENT naming the field otherwise.
absl::Status ValidateJointsCase(const JointsCase& c);

// The chain's measures in root coordinates (the reports' planar stand-in):
// the bones' lengths and the target's distance from the root. For a case
// that ValidateJointsCase accepts.
struct JointsChainLengths {
  double upper = 0.0;
  double lower = 0.0;
  double target_distance = 0.0;
};
JointsChainLengths MeasureJointsChain(const JointsCase& c);

// Verifies `claim` as an answer to `c`; never throws. options.minimize sets
// verbosity only; the minimiser's tolerances are its own (tight) ones. The
// Report's geometry holds d, d_max (as sum), d_min (as difference) and the
// tolerance in root coordinates; optimum is Ceres' best for the aimed
// target.
Report VerifyJoints(const VerifierOptions& options, const JointsCase& c,
                    const JointsClaim& claim);

}  // namespace ik::verify

#endif  // IK_VERIFY_JOINTS_VERIFIER_H_
