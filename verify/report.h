// The verdict on one claim: the checks it must pass, the failures with their
// numbers, and what the verifier derived. Every verifier (rigid, reach
// shaping, 3D) returns a Report; ik-verify's outputs read them.
#ifndef IK_VERIFY_REPORT_H_
#define IK_VERIFY_REPORT_H_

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
  // Reach shaping and 3D (reach_shaping_checks.h, verifier_3d.h):
  kLimits,       // pose within the joint limits; the limits rule's choice
  kStretch,      // stretch_factor and the stretched limb's answer
  kSoften,       // soften_distance and the softened target's answer
  kPolePlane,    // 3D: elbow in the root-target-pole plane, on the pole side
  kBoneLengths,  // 3D: |elbow - root| = upper, |end - elbow| = lower
  kElbowAngle,   // 3D: elbow_angle = the interior bend of the positions
  kBendNormal,   // 3D: bend_normal unit and = u x w
  // Joint frames (joints_verifier.h):
  kQuaternion,   // corrections unit, w >= 0 (the sign rule)
  kHingeAxis,    // elbow correction about the hinge axis, opening branch
  kFrames,       // frames, elbow and end = the corrections applied
  kWeight,       // corrections nlerp from identity of full-weight ones
  kEndRotation,  // end correction turns the end toward end_rotation
};
inline constexpr int kNumChecks = 24;
static_assert(static_cast<int>(Check::kEndRotation) + 1 == kNumChecks,
              "kNumChecks counts the enumerators of Check");

// "case_valid", "finite", "angle_range", ... (the names tests and files use).
std::string_view CheckName(Check check);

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

// Appends a failure of `check` with its message to `report`.
void Fail(Report& report, Check check, std::string message);

}  // namespace ik::verify

#endif  // IK_VERIFY_REPORT_H_
