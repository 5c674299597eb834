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
  // Joint limits (planar) or elbow limits (spatial, joint frames) exclude
  // every answer the API's outcome table gives (ClassifyGeometry in
  // geometry.h evaluates that table).
  kLimited,
};

// Joint limits of the planar limb, radians, in Pose's frames: shoulder
// absolute from +x, elbow relative to the upper bone. Valid when each bound is
// finite, within [-pi, pi], and min <= max.
struct JointLimits {
  double shoulder_min_rad = -3.141592653589793;
  double shoulder_max_rad = 3.141592653589793;
  double elbow_min_rad = -3.141592653589793;
  double elbow_max_rad = 3.141592653589793;
};

// Stretch as the API defines it: ignored when !enabled; else max_ratio is
// finite and >= 1.
struct StretchSpec {
  bool enabled = false;
  double max_ratio = 1.0;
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
  // Optional joint limits; cannot be combined with stretch or soften.
  std::optional<JointLimits> limits;
  // Optional stretch; cannot be combined with soften.
  StretchSpec stretch;
  // Soft IK, in [0, 1], 0 = off.
  double soften = 0.0;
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
  // The bone scale the answer reports (>= 1, exactly 1 when not stretched);
  // nullopt when the answer does not carry it (a batch without stretch).
  std::optional<double> stretch_factor;
  // |target - softened target| the answer reports, limb units; nullopt when
  // the answer does not carry it (a batch without soften).
  std::optional<double> soften_distance;
};

// --- Spatial limbs (Solve3) --------------------------------------------------
// Right-handed frame, limb units.

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

struct Limb3 {
  Vec3 root;
  double upper_length = 1.0;
  double lower_length = 1.0;
};

// The interior bend's range, radians, 0 <= min <= max <= pi (0 straight).
struct HingeLimits {
  double min_angle_rad = 0.0;
  double max_angle_rad = 3.141592653589793;
};

// One Solve3 request.
struct Case3 {
  Limb3 limb;
  Vec3 target;
  // The elbow lies in the plane through root, target and pole, on its side.
  Vec3 pole;
  // As Case::tolerance.
  double tolerance = 0.0;
  StretchSpec stretch;
  double soften = 0.0;
  // Optional bounds on the claim's elbow_angle_rad; cannot be combined with
  // stretch or soften.
  std::optional<HingeLimits> elbow_limits;
};

// One Solve3 answer.
struct Claim3 {
  Outcome outcome = Outcome::kUnspecified;
  Vec3 elbow;
  Vec3 end;
  // Interior bend, [0, pi], 0 = straight.
  double elbow_angle_rad = 0.0;
  // Unit u x w (u: root -> end, w: perpendicular to u toward the elbow).
  Vec3 bend_normal;
  double miss_distance = 0.0;
  std::optional<double> stretch_factor;
  std::optional<double> soften_distance;
};

// --- Joint frames (SolveJoints) ----------------------------------------------
// Model space unless a name says otherwise; see joints_verifier.h for the
// root coordinates the reach is judged in.

// A joint's model-space transform as a skeleton composes it: the columns of
// its affine matrix (p maps to x_axis p.x + y_axis p.y + z_axis p.z +
// origin); the axes may carry scale, shear or a mirror.
struct Frame3 {
  Vec3 x_axis{1.0, 0.0, 0.0};
  Vec3 y_axis{0.0, 1.0, 0.0};
  Vec3 z_axis{0.0, 0.0, 1.0};
  Vec3 origin;
};

// A rotation as a quaternion: (x, y, z) the vector part, w the scalar part;
// the default is the identity.
struct Quat {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double w = 1.0;
};

// One SolveJoints request.
struct JointsCase {
  Frame3 root_joint;
  Frame3 elbow_joint;  // a descendant of root_joint
  Frame3 end_joint;    // a descendant of elbow_joint
  Vec3 target;         // where end_joint's origin should go
  Vec3 pole;           // a point: the elbow bends toward it
  // The hinge axis in elbow_joint's space, any non-zero length.
  Vec3 elbow_axis{0.0, 0.0, 1.0};
  double twist_angle_rad = 0.0;
  double weight = 1.0;  // [0, 1]
  double soften = 0.0;  // [0, 1], 0 = off
  // Root units, >= 0; 0 selects 1e-9 * (upper + lower) in root coordinates.
  double tolerance = 0.0;
  std::optional<HingeLimits> elbow_limits;
  // end_joint's requested model rotation, any non-zero length.
  std::optional<Quat> end_rotation;
  double end_rotation_weight = 1.0;  // [0, 1]
};

// One SolveJoints answer.
struct JointsClaim {
  Outcome outcome = Outcome::kUnspecified;
  Quat root_correction;   // root_joint's local space
  Quat elbow_correction;  // elbow_joint's local space
  Quat end_correction;    // end_joint's local space
  Vec3 elbow;             // after the corrections
  Vec3 end;               // after the corrections
  // Interior bend after the corrections, root coordinates, [0, pi].
  double elbow_angle_rad = 0.0;
  double miss_distance = 0.0;    // |end - target|
  double soften_distance = 0.0;  // root units
  Frame3 root_joint;             // the frames after the corrections
  Frame3 elbow_joint;
  Frame3 end_joint;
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
