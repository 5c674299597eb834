// Numerical inverse kinematics with Ceres: the verifier's independent answer.
//
// Minimises |FK(shoulder, elbow) - target|^2 over both angles from several
// deterministic starts. Knows nothing of the closed form: it finds the best
// pose the way any optimiser would, so agreement with the analytic solver is
// evidence that the latter is right.
//
// Example:
//   ik::verify::NumericalOptimum best =
//       ik::verify::Minimize({}, c, /*claim_start=*/nullptr);
//   if (best.miss_distance <= tol) ...  // reachable
#ifndef IK_VERIFY_NUMERICAL_IK_H_
#define IK_VERIFY_NUMERICAL_IK_H_

#include <string>

#include "ceres/ceres.h"
#include "verify/types.h"

namespace ik::verify {

// The end of a limb rooted at the origin, for the residuals below (any
// scalar type T, so Ceres can differentiate it): the end effector and the
// lower bone's direction, which is the upper one's (angles[0], the shoulder)
// rotated by the elbow (angles[1]). Radians; lengths in the caller's units.
template <typename T>
struct LimbEnd {
  T end_x;
  T end_y;
  T lower_cos;
  T lower_sin;
};

template <typename T>
LimbEnd<T> LimbEndAt(double upper_length, double lower_length,
                     const T* angles) {
  using std::cos;
  using std::sin;
  const T cu = cos(angles[0]);
  const T su = sin(angles[0]);
  const T ce = cos(angles[1]);
  const T se = sin(angles[1]);
  const T cl = cu * ce - su * se;
  const T sl = su * ce + cu * se;
  return {upper_length * cu + lower_length * cl,
          upper_length * su + lower_length * sl, cl, sl};
}

// What both residuals below hold: the limb's lengths and the target, in the
// caller's units.
struct LimbAndTarget {
  double upper_length;
  double lower_length;
  Vec2 target;
};

// Residual of the end effector from the target, in the root frame. Lengths
// and target are in units chosen by the caller (Minimize uses upper + lower,
// so residuals are O(1) whatever the limb's size). Parameters: angles[0] the
// shoulder angle, angles[1] the elbow angle, radians, any finite values.
class EndEffectorResidual : private LimbAndTarget {
 public:
  EndEffectorResidual(double upper, double lower, Vec2 goal)
      : LimbAndTarget{upper, lower, goal} {}

  template <typename T>
  bool operator()(const T* angles, T* residual) const {
    const LimbEnd<T> limb = LimbEndAt(upper_length, lower_length, angles);
    residual[0] = limb.end_x - target.x;
    residual[1] = limb.end_y - target.y;
    return true;
  }

  // An autodiff cost function (2 residuals, 1 block of 2 angles) owning a
  // copy of this functor, for ceres::Problem::AddResidualBlock.
  static ceres::CostFunction* Create(double upper_length, double lower_length,
                                     Vec2 target);
};

// The gradient of 1/2 |EndEffectorResidual|^2 with respect to the angles, as
// a residual: its zeros are the stationary points of the same objective.
// Levenberg-Marquardt on EndEffectorResidual (Gauss-Newton) converges slowly
// to an unreachable target, where the optimum is a stretched or folded pose
// at which the residual's Jacobian is singular; Newton's method on this
// residual (its Jacobian is the true Hessian) converges quadratically there.
// Used only to polish a Levenberg-Marquardt result, and kept only if it
// lowers the miss, since it converges to saddles as readily as to minima.
class StationarityResidual : private LimbAndTarget {
 public:
  StationarityResidual(double upper, double lower, Vec2 goal)
      : LimbAndTarget{upper, lower, goal} {}

  template <typename T>
  bool operator()(const T* angles, T* gradient) const {
    const LimbEnd<T> limb = LimbEndAt(upper_length, lower_length, angles);
    const T rx = limb.end_x - target.x;
    const T ry = limb.end_y - target.y;
    // d end / d shoulder turns the whole arm: perp(end); d end / d elbow
    // turns the lower bone: perp(lower bone).
    gradient[0] = rx * -limb.end_y + ry * limb.end_x;
    gradient[1] = lower_length * (rx * -limb.lower_sin + ry * limb.lower_cos);
    return true;
  }
};

// Which Ceres minimiser runs each start.
enum class Engine {
  // ceres::TinySolver: dense Levenberg-Marquardt for small fixed-size
  // problems, about 1 us per start. The default.
  kTinySolver,
  // ceres::Solve: the general solver (DENSE_QR), about 40 us per start, for
  // cross-checking the fast one. Its gradient test is on the projected
  // gradient x - (x [+] -g), which rounds to zero early at a quartic minimum
  // (a target exactly at a boundary): there it stops ~1e-11 (s + d) short.
  kCeresSolver,
};

struct MinimizeOptions {
  // Default kTinySolver.
  Engine engine = Engine::kTinySolver;

  // Starts on a grid_size x grid_size grid over (shoulder, elbow), offset
  // from the target's direction and from the symmetric points where the
  // gradient vanishes. Default 3 (nine starts).
  int grid_size = 3;

  // Also start from the claimed angles, if Minimize is given them. They can
  // only lower the optimum, so a claim better than every grid start is never
  // misjudged as worse than the "optimum". Default true.
  bool start_from_claim = true;

  // Stop at the first start whose miss is within early_exit_relative_miss *
  // (upper + lower + d) of the triangle-inequality bound max(0, d - s, f - d),
  // below which no pose can go (|end - root| is in [f, s] for every pose):
  // later starts could only shave rounding off the optimum, and no decision
  // the verifier makes depends on that. The bound only stops the search; the
  // optimum reported is always one Ceres found. A start that falls short of
  // it (a saddle, a stalled run) never stops it. Default true.
  bool early_exit = true;
  // Default 1e-12.
  double early_exit_relative_miss = 1e-12;

  // Iterations per start. Default 100.
  int max_num_iterations = 100;

  // Convergence tests, far tighter than Ceres' defaults (which stop near a
  // 1e-5 residual): a reached pose must come out at rounding level. Residuals
  // are in units of upper + lower.
  //
  // ceres::Solve only: relative cost change. (TinySolver's test is on the
  // absolute change, meaningless for costs from 1e-30 to 1e12, so it is
  // off.) Default 1e-20.
  double function_tolerance = 1e-20;
  // Max-norm of the (scaled) gradient. Default 1e-20.
  double gradient_tolerance = 1e-20;
  // Step size relative to |angles|. Default 1e-13.
  double parameter_tolerance = 1e-13;
  // TinySolver only: stop once 1/2 |residual|^2 is below this. Default 1e-34
  // (a residual of ~1.4e-17 total lengths).
  double cost_threshold = 1e-34;

  // Polish each start that falls short of the triangle bound (see
  // early_exit) with Newton's method on StationarityResidual, keeping the
  // result only if it lowers the miss. Default true.
  bool polish = true;
  // Default 20.
  int polish_max_iterations = 20;
  // Default 1e-15.
  double polish_parameter_tolerance = 1e-15;

  // Initial trust region radius. Ceres' default (1e4) makes the first steps
  // jump whole turns and get rejected; 1 suits angles. Default 1.
  double initial_trust_region_radius = 1.0;

  // MinimizeInBox only: starts on a box_grid_size x box_grid_size grid
  // inside the limits' box (plus its four corners). Default 4.
  int box_grid_size = 4;

  // Let ceres::Solve log its progress (to glog). Default false: silent.
  bool verbose = false;
};

// The best pose the numerical minimisation found, and how it got there.
struct NumericalOptimum {
  // |end - target|, limb units, evaluated with the verifier's own forward
  // kinematics in the root frame.
  double miss_distance = 0.0;
  // The best angles, wrapped into the API's ranges.
  double shoulder_angle_rad = 0.0;
  double elbow_angle_rad = 0.0;
  // |end - root| of the best pose, limb units.
  double reach = 0.0;
  // Iterations of the start that gave the best pose, and of all starts.
  int iterations = 0;
  int total_iterations = 0;
  // Starts run, and whether the best came from the claimed angles.
  int starts = 0;
  bool best_from_claim = false;
  bool early_exit = false;
  // Whether the best pose is a Newton polish of its start's result.
  bool polished = false;
  // Termination of the best start: ceres::CONVERGENCE or NO_CONVERGENCE
  // (TinySolver's statuses map onto these), and the engine's own name for
  // it ("COST_TOO_SMALL", "CONVERGENCE", ...).
  ceres::TerminationType termination_type = ceres::NO_CONVERGENCE;
  std::string termination;
  // Wall time of the whole minimisation.
  double seconds = 0.0;
};

// Minimises the end effector's distance to c.target over both angles.
//
// Preconditions: ValidateCase(c) is OK. `claim_start` may be null; when it is
// not and its angles are finite (and options.start_from_claim), it is one more
// start, run after the grid. Never throws; never returns NaN for valid input.
//
// Beyond reach every target on one ray from the root has the same closest
// pose, so a target more than 1e6 total lengths away is pulled in along its
// ray for the optimiser (keeping its residuals representable); the reported
// miss is still measured to the real target.
NumericalOptimum Minimize(const MinimizeOptions& options, const Case& c,
                          const Pose* claim_start);

// Minimises the end effector's distance to c.target over the angles within
// `box` (shoulder in [shoulder_min, shoulder_max], elbow in [elbow_min,
// elbow_max], exactly, no wrapping): the best limit-respecting pose. Always
// ceres::Solve (TinySolver has no bounds) with
// Problem::SetParameterLowerBound/UpperBound; a zero-width interval is held
// constant. Starts: box_grid_size^2 grid points inside the box, its four
// corners, and the claimed angles (clamped into the box; a shoulder of +pi
// counts as -pi) when given. No polish and no early exit. The returned angles
// lie in the box (not wrapped).
//
// Preconditions: ValidateCase(c) is OK and `box` is valid
// (ValidateReachShaping).
NumericalOptimum MinimizeInBox(const MinimizeOptions& options, const Case& c,
                               const JointLimits& box, const Pose* claim_start);

}  // namespace ik::verify

#endif  // IK_VERIFY_NUMERICAL_IK_H_
