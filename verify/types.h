// Input and claim types of the independent verifier.
//
// These deliberately duplicate the shapes of the API (proto/ik/v1/ik.proto)
// instead of reusing the solver's types, so that the verifier shares no code
// with the analytic solver it checks.
//
// Frame: planar, x right, y up. Lengths and positions share the caller's unit;
// angles are radians, counter-clockwise positive.
#ifndef IK_VERIFY_TYPES_H_
#define IK_VERIFY_TYPES_H_

#include <optional>
#include <string_view>

namespace ik::verify {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

// The upper bone runs root -> elbow, the lower bone elbow -> end effector.
struct Limb {
  Vec2 root;
  double upper_length = 1.0;
  double lower_length = 1.0;
};

// The requested sign of the elbow angle.
enum class Bend { kPositive, kNegative };

// The API's outcomes, plus kUnspecified for an answer that carries none (the
// proto's OUTCOME_UNSPECIFIED or an unknown value), which always fails.
enum class Outcome {
  kUnspecified,
  kReached,
  kReachedSingular,
  kTooFar,
  kTooClose,
  kTargetAtRoot,
};

// One request, as a user sends it to Solve.
struct Case {
  Limb limb;
  Vec2 target;
  Bend bend = Bend::kPositive;
  // Absolute, limb units, >= 0; 0 selects 1e-9 * (upper + lower).
  double tolerance = 0.0;
  // Upper bone direction for a target at the root; (0, 0) means +x.
  Vec2 reference_direction{1.0, 0.0};
};

struct Pose {
  // Absolute angle of the upper bone from +x; the API promises (-pi, pi].
  double shoulder_angle_rad = 0.0;
  // Lower bone relative to the upper bone; the API promises [-pi, pi].
  double elbow_angle_rad = 0.0;
  // Absent when the answer does not carry it (SolveBatch has no elbow).
  std::optional<Vec2> elbow;
  Vec2 end;
};

// An answer to check, as the API returns it.
struct Claim {
  Outcome outcome = Outcome::kUnspecified;
  Pose pose;
  double miss_distance = 0.0;
  // True when the answer can carry other_pose (Solve, SolveStream), so its
  // presence is checked: set exactly for kReached. False for SolveBatch.
  bool reports_other_pose = false;
  std::optional<Pose> other_pose;
};

// Lower-case names ("reached", "too_far", "positive"...), for reports, case
// files and logs. The Parse functions accept these names and return nullopt
// for anything else.
std::string_view OutcomeName(Outcome outcome);
std::string_view BendName(Bend bend);
std::optional<Outcome> ParseOutcome(std::string_view name);
std::optional<Bend> ParseBend(std::string_view name);

}  // namespace ik::verify

#endif  // IK_VERIFY_TYPES_H_
