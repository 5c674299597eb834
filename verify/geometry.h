// The verifier's own geometry of the planar two-bone limb: forward kinematics,
// angle arithmetic, and the API's classification of a target.
//
// Written from the API's definitions (proto/ik/v1/ik.proto), not from the
// solver: the forward kinematics composes the lower bone as a rotation of the
// upper bone's direction (the solver uses the summed angle), and nothing here
// solves for angles.
#ifndef IK_VERIFY_GEOMETRY_H_
#define IK_VERIFY_GEOMETRY_H_

#include <numbers>
#include <optional>
#include <string_view>

#include "absl/status/status.h"
#include "verify/types.h"

namespace ik::verify {

inline constexpr double kPi = std::numbers::pi;
// The API's default tolerance, relative to upper + lower.
inline constexpr double kDefaultRelativeTolerance = 1e-9;
// The API's bound on every length, coordinate and tolerance.
inline constexpr double kMaxMagnitude = 1e300;

// Elbow and end positions relative to the root (the root is not added, so
// these carry rounding of ~1e-16 * (upper + lower) only). Angles in radians
// as in Pose; any finite values (no wrapping is needed or done).
struct LimbOffsets {
  Vec2 elbow;
  Vec2 end;
};
LimbOffsets ForwardOffsets(double upper_length, double lower_length,
                           double shoulder_angle_rad, double elbow_angle_rad);

// The pose with the given angles (stored as given) and absolute positions
// root + ForwardOffsets; positions carry rounding of ~1e-16 * (|root| +
// upper + lower).
Pose ForwardKinematics(const Limb& limb, double shoulder_angle_rad,
                       double elbow_angle_rad);

// `angle_rad` wrapped into (-pi, pi] (the API's shoulder range). Finite input.
double WrapAngle(double angle_rad);
// The signed smallest rotation from `b_rad` to `a_rad`, in [-pi, pi]; exact
// for arguments within a few turns. Finite inputs.
double AngleBetween(double a_rad, double b_rad);

double Norm(Vec2 v);
double Distance(Vec2 a, Vec2 b);

// The distance root -> end of a limb whose interior bend (0 straight, pi
// folded) is `bend_rad`: the law of cosines, evaluated as
// sqrt((upper - lower)^2 + 4 upper lower cos^2(bend / 2)), a sum of
// non-negative terms, so it keeps its precision near folded. Lengths > 0.
double DistanceAtBend(double upper_length, double lower_length,
                      double bend_rad);

// The tolerance the API applies: case.tolerance, or the default relative one
// when it is 0.
double EffectiveTolerance(const Case& c);

// The quantities the API's outcome table is written in, for one case.
struct Geometry {
  Vec2 offset;                    // target - root; exact for nearby points
  double distance = 0.0;          // d = |target - root|
  double sum = 0.0;               // s = upper + lower, as a double
  double difference = 0.0;        // f = |upper - lower|, as a double
  double tolerance = 0.0;         // tol, EffectiveTolerance
  double target_angle_rad = 0.0;  // direction of offset, (-pi, pi]
  // d - s and f - d: exact (Sterbenz) wherever d is within a factor 2 of s
  // (or f), so near every boundary.
  double beyond_reach = 0.0;
  double inside_hole = 0.0;
};
Geometry MeasureGeometry(const Case& c);

// Which edge case a target is: the outcome, with singular targets split by
// the boundary they sit on.
enum class EdgeClass {
  kReached,            // f + tol < d < s - tol
  kSingularStretched,  // |d - s| <= tol, the nearer boundary
  kSingularFolded,     // |d - f| <= tol, the nearer boundary
  kTooFar,             // d > s + tol
  kTooClose,           // d < f - tol
  kTargetAtRoot,       // d <= tol
};
inline constexpr int kNumEdgeClasses = 6;
static_assert(static_cast<int>(EdgeClass::kTargetAtRoot) + 1 == kNumEdgeClasses,
              "kNumEdgeClasses counts the enumerators of EdgeClass");

// The API's table (first matching row wins: at root, too far, too close,
// singular, reached; between the two singular rows the nearer boundary wins,
// ties stretched), with every row comparing the same exact gap (beyond_reach
// or inside_hole) with tol. Evaluating `d > s + tol` literally
// instead rounds s + tol, and for d = fl(s + tol) with s + tol rounded down
// leaves a one-ulp hole that is neither too far nor singular (|d - s| > tol)
// although d > s; the same holds at f - tol.
EdgeClass ClassifyGeometry(const Geometry& g);

Outcome OutcomeOf(EdgeClass edge_class);
// "reached", "singular_stretched", ..., for tables and files.
std::string_view EdgeClassName(EdgeClass edge_class);

// OK when the case meets the API's preconditions (finite lengths in
// (0, kMaxMagnitude], finite coordinates, tolerance and reference direction of
// magnitude <= kMaxMagnitude, tolerance >= 0); INVALID_ARGUMENT naming the
// first offending field otherwise.
// Also rejects invalid limits, stretch and soften (ValidateReachShaping).
absl::Status ValidateCase(const Case& c);

// OK when the optional features meet the API's preconditions: each limit
// finite in [-pi, pi] with min <= max; max_ratio finite and >= 1 when stretch
// is enabled; soften in [0, 1] (NaN fails); limits not combined with an
// enabled stretch or a non-zero soften; stretch not combined with soften.
absl::Status ValidateReachShaping(const std::optional<JointLimits>& limits,
                                  const StretchSpec& stretch, double soften);

}  // namespace ik::verify

#endif  // IK_VERIFY_GEOMETRY_H_
