// The independent cross-check of an IK answer.
//
// Given a case (limb, target, bend, tolerance) and a claimed answer (outcome,
// pose, miss_distance as the API returns them), re-derives the answer with
// Ceres (numerical_ik.h) and the verifier's own geometry (geometry.h), and
// says whether the claim is right, naming every check it fails, and which
// edge case the target is. Shares no code with the analytic solver.
//
// Example:
//   ik::verify::Report r = ik::verify::Verify({}, c, claim);
//   if (!r.passed()) LOG(ERROR) << r.FullReport();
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
#ifndef IK_VERIFY_VERIFIER_H_
#define IK_VERIFY_VERIFIER_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "verify/geometry.h"
#include "verify/numerical_ik.h"
#include "verify/types.h"

namespace ik::verify {

// The checks a claim must pass; Report::failures names the failed ones.
enum class Check {
  kCaseValid,          // the case meets the API's preconditions
  kFinite,             // no NaN or infinity anywhere in the claim
  kAngleRange,         // shoulder in (-pi, pi], elbow in [-pi, pi]
  kForwardKinematics,  // positions are the verifier's FK of the angles
  kMissDistance,       // miss_distance = |end - target|, >= 0
  kOptimality,         // miss no worse than the numerical optimum + tol
  kOutcome,            // outcome = the independently derived one
  kReachedMiss,        // REACHED: miss at rounding level; SINGULAR: <= tol
  kBend,               // elbow sign = requested, where the outcome has one
  kClosestPose,        // unreached/singular/at-root pose is the documented one
  kOtherPose,          // other_pose set exactly for REACHED, mirror-image
  kDerivation,         // numerical and geometric derivations agree
  // Limits, stretch, soften, 3D (verifier_extensions.h, verifier3.h):
  kLimits,       // pose within the joint limits; the limits rule's choice
  kStretch,      // stretch_factor and the stretched limb's answer
  kSoften,       // soften_distance and the softened target's answer
  kPolePlane,    // 3D: elbow in the root-target-pole plane, on the pole side
  kBoneLengths,  // 3D: |elbow - root| = upper, |end - elbow| = lower
  kElbowAngle,   // 3D: elbow_angle = the interior bend of the positions
  kBendNormal,   // 3D: bend_normal unit and = u x w
};
inline constexpr int kNumChecks = 19;

// "case_valid", "finite", "angle_range", ... (the names tests and files use).
std::string_view CheckName(Check check);

struct VerifierOptions {
  MinimizeOptions minimize;

  // Rounding allowance, in units of eps * scale, where scale is |root|_1 +
  // upper + lower for positions (+ d for distances to the target): doubles
  // carry positions to ~1e-16 of their magnitude and no better. Default 64
  // (~1.4e-14 relative).
  double rounding_factor = 64.0;

  // How close to the tolerance boundary the numerical optimum can decide,
  // relative to s + d: Levenberg-Marquardt converges slowly to a stretched or
  // folded optimum (the residual's Jacobian is singular there), so the best
  // miss can stand ~1e-12 (s + d) above the true minimum. Keep it >=
  // minimize.early_exit_relative_miss. Default 1e-12.
  double boundary_resolution = 1e-12;

  // Allowance for angles of the closed-form poses (stretched, folded,
  // at-root), radians. Default 1e-12.
  double angle_tolerance_rad = 1e-12;

  // REACHED answers must hit the target to rounding level, as the API says
  // ("~0 (rounding only) when reached"); false accepts any miss <= tol.
  // Default true.
  bool strict_reached = true;

  // Limits: how close to the slack kLimitSlackRad a candidate pose's
  // violation may be before the verifier calls the limit test undecided and
  // accepts either choice (its reached poses are numerical, good to ~1e-15
  // rad). Default 5e-13.
  double limit_decision_band_rad = 5e-13;
};

struct Failure {
  Check check;
  std::string message;  // with the numbers that failed
};

// The verdict on one claim, Ceres Summary style.
struct Report {
  // Empty iff the claim passed.
  std::vector<Failure> failures;

  // The edge case the target is, and the outcome the verifier expects.
  EdgeClass edge_class = EdgeClass::kReached;
  Outcome expected_outcome = Outcome::kUnspecified;
  // The API's table alone, and whether it decided (the numerical optimum was
  // within rounding of the tolerance boundary).
  EdgeClass geometric_class = EdgeClass::kReached;
  bool decided_by_geometry = false;

  NumericalOptimum optimum;

  // Largest |claimed position - FK of claimed angles|, limb units, and the
  // same relative to |root|_1 + upper + lower.
  double position_error = 0.0;
  double relative_position_error = 0.0;
  // |claimed end - target| - numerical optimum's miss, limb units, and
  // relative to upper + lower (positive: the claim is worse).
  double miss_gap = 0.0;
  double relative_miss_gap = 0.0;

  // The geometry the verdict was judged in.
  Geometry geometry;

  // Limits only: the best limit-respecting pose Ceres found (MinimizeInBox),
  // when the verdict needed it (a LIMITED claim or expected outcome).
  std::optional<NumericalOptimum> bounded_optimum;
  // Stretch only: the factor the verifier expects (1 when not stretched).
  double expected_stretch_factor = 1.0;
  // Soften only: the verifier's softened target and |target - it|.
  std::optional<Vec2> softened_target;
  double expected_soften_distance = 0.0;

  bool passed() const { return failures.empty(); }
  bool Failed(Check check) const;
  // "PASS reached" or "FAIL too_far: outcome, optimality".
  std::string BriefReport() const;
  // Every failure with its numbers, and the optimum, one per line.
  std::string FullReport() const;
};

// Verifies `claim` as an answer to `c`. Cases with limits, stretch or soften
// are judged as verifier_extensions.h describes. Never throws for any input
// (NaN, infinities, an invalid case: those fail a named check); the only cost
// is the minimisation (~1 us per start with the default engine, 1-10 starts).
// Thread-safe: no shared state.
Report Verify(const VerifierOptions& options, const Case& c,
              const Claim& claim);

}  // namespace ik::verify

#endif  // IK_VERIFY_VERIFIER_H_
