// Joint-frame answers: the corrections applied with Eigen, the reach judged
// against Ceres in root coordinates (joints_verifier.h).
#include "verify/joints_verifier.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "Eigen/Dense"
#include "Eigen/Geometry"
#include "ceres/ceres.h"
#include "ceres/rotation.h"
#include "verify/geometry.h"
#include "verify/reach_shaping_checks.h"
#include "verify/text.h"

namespace ik::verify {
namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using text::Num;

constexpr double kEps = std::numeric_limits<double>::epsilon();

Vector3d ToEigen(const Vec3& v) { return {v.x, v.y, v.z}; }
Quaterniond ToEigen(const Quat& q) { return {q.w, q.x, q.y, q.z}; }

std::string Text(const Vector3d& v) {
  return text::Cat("(", Num(v.x()), ", ", Num(v.y()), ", ", Num(v.z()), ")");
}
std::string Text(const Quat& q) {
  return text::Cat("(", Num(q.x), ", ", Num(q.y), ", ", Num(q.z), ", ",
                   Num(q.w), ")");
}

// An affine map p -> linear p + origin.
struct Affine {
  Matrix3d linear = Matrix3d::Identity();
  Vector3d origin = Vector3d::Zero();
};

Affine ToAffine(const Frame3& f) {
  Affine a;
  a.linear.col(0) = ToEigen(f.x_axis);
  a.linear.col(1) = ToEigen(f.y_axis);
  a.linear.col(2) = ToEigen(f.z_axis);
  a.origin = ToEigen(f.origin);
  return a;
}

Affine operator*(const Affine& a, const Affine& b) {
  return {a.linear * b.linear, a.origin + a.linear * b.origin};
}

Affine Inverse(const Affine& a) {
  const Matrix3d inverse = a.linear.inverse();
  return {inverse, -(inverse * a.origin)};
}

// The rotation of q as a linear map (normalised first: its unit length is
// the quaternion check's, not the frames').
Affine Turn(const Quat& q) {
  return {ToEigen(q).normalized().toRotationMatrix(), Vector3d::Zero()};
}

Vector3d Perpendicular(const Vector3d& v, const Vector3d& unit_axis) {
  return v - unit_axis * unit_axis.dot(v);
}

// The angle between two vectors, [0, pi].
double AngleBetween(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The angle of the rotation taking a to b, [0, pi] (either sign of each).
double RotationAngle(const Quaterniond& a, const Quaterniond& b) {
  const Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

bool Bounded(double v) {
  return std::isfinite(v) && std::abs(v) <= kMaxMagnitude;
}
bool Bounded(const Vec3& v) {
  return Bounded(v.x) && Bounded(v.y) && Bounded(v.z);
}

// m is a rotation times a uniform scale (kJointsRigidityTolerance), with a
// positive determinant when `proper`.
bool IsSimilarity(const Matrix3d& m, bool proper) {
  const double largest = m.cwiseAbs().maxCoeff();
  if (!(largest > 0.0)) return false;
  const Matrix3d n = m / largest;
  const Matrix3d gram = n.transpose() * n;
  const double k = gram.trace() / 3.0;
  if (!(k > 0.0)) return false;
  if (!((gram - k * Matrix3d::Identity()).cwiseAbs().maxCoeff() <=
        kJointsRigidityTolerance * k)) {
    return false;
  }
  const double det = n.determinant();
  return proper ? det > 0.0 : det != 0.0;
}

// The proper rotation factor of invertible m (its polar decomposition's
// orthogonal factor U V^T, negated when det m < 0).
Matrix3d RotationFactor(const Matrix3d& m) {
  const Eigen::JacobiSVD<Matrix3d> svd(
      m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0.0) r = -r;
  return r;
}

double ConditionNumber(const Matrix3d& m) {
  const Eigen::JacobiSVD<Matrix3d> svd(m);
  const Vector3d s = svd.singularValues();
  return s(0) / s(2);
}

// Unit, w >= 0, at w = 0 the first non-zero of x, y, z positive.
bool HasCanonicalSign(const Quat& q) {
  if (q.w > 0.0) return true;
  if (q.w < 0.0) return false;
  const double first = q.x != 0.0 ? q.x : q.y != 0.0 ? q.y : q.z;
  return first > 0.0;
}

bool IsIdentity(const Quat& q) {
  return std::hypot(q.x, q.y, q.z) <= kQuaternionTolerance &&
         std::abs(q.w - 1.0) <= kQuaternionTolerance;
}

// The full-weight correction whose nlerp from the identity by `weight`
// (0 < weight < 1) is `weighted` (unit, w >= 0): same axis, half-angle alpha
// with sin(alpha - beta) = (1 - weight) sin(beta) / weight, beta the
// weighted one's half-angle. nullopt when no unit quaternion with w >= 0
// interpolates to it.
std::optional<Quaterniond> FullWeight(const Quaterniond& weighted,
                                      double weight) {
  const double s = weighted.vec().norm();
  const double beta = std::atan2(s, weighted.w());
  if (!(s > 0.0)) return Quaterniond::Identity();
  const double sine = (1.0 - weight) * std::sin(beta) / weight;
  if (!(sine <= 1.0 + kQuaternionTolerance)) return std::nullopt;
  const double alpha = beta + std::asin(std::min(sine, 1.0));
  if (!(alpha <= 0.5 * kPi + kQuaternionTolerance)) return std::nullopt;
  const Vector3d axis = weighted.vec() / s;
  const Vector3d v = axis * std::sin(alpha);
  return Quaterniond(std::cos(alpha), v.x(), v.y(), v.z());
}

// --- The chain in root coordinates and its numerical optimum --------------

struct RootChain {
  Matrix3d elbow_linear;   // L
  Vector3d elbow;          // e
  Vector3d end;            // n
  Vector3d end_in_elbow;   // the end in elbow_joint's space
  Vector3d axis_in_elbow;  // unit(h)
  Vector3d axis;           // a
  Vector3d target;
  Vector3d pole;
  double upper = 0.0;
  double lower = 0.0;
};

RootChain ToRootChain(const JointsCase& c) {
  const Affine root = ToAffine(c.root_joint);
  const Affine elbow = ToAffine(c.elbow_joint);
  const Affine to_root = Inverse(root);
  const auto point = [&](const Vec3& p) {
    return Vector3d(to_root.linear * (ToEigen(p) - root.origin));
  };
  RootChain r;
  r.elbow_linear = to_root.linear * elbow.linear;
  r.elbow = point(c.elbow_joint.origin);
  r.end = point(c.end_joint.origin);
  r.end_in_elbow =
      elbow.linear.inverse() * (ToEigen(c.end_joint.origin) - elbow.origin);
  r.axis_in_elbow = ToEigen(c.elbow_axis).normalized();
  r.axis = (r.elbow_linear * r.axis_in_elbow).normalized();
  r.target = point(c.target);
  r.pole = point(c.pole);
  r.upper = r.elbow.norm();
  r.lower = (r.end - r.elbow).norm();
  return r;
}

// The end after the elbow turns by `turn` (elbow space), root coordinates.
Vector3d EndAfterElbowTurn(const RootChain& r, const Quaterniond& turn) {
  return r.elbow + r.elbow_linear * (turn * r.end_in_elbow);
}

// The residual of the end from the target, in units of `size`, over the
// hinge turn (radians, about axis_in_elbow from the input pose) and the
// root's rotation (angle-axis, root coordinates).
class HingeAndRootResidual {
 public:
  HingeAndRootResidual(const RootChain& r, const Vector3d& target, double size)
      : r_(r), target_(target), k_(1.0 / size) {}

  template <typename T>
  bool operator()(const T* turn, const T* rotation, T* residual) const {
    using std::cos;
    using std::sin;
    const Vector3d& v = r_.end_in_elbow;
    const Vector3d& k = r_.axis_in_elbow;
    const Vector3d kxv = k.cross(v);
    const double kdv = k.dot(v);
    const T c = cos(turn[0]);
    const T s = sin(turn[0]);
    T turned[3];
    for (int i = 0; i < 3; ++i) {
      turned[i] = v(i) * c + kxv(i) * s + k(i) * kdv * (T(1.0) - c);
    }
    T end[3];
    for (int i = 0; i < 3; ++i) {
      end[i] = T(r_.elbow(i));
      for (int j = 0; j < 3; ++j) end[i] += r_.elbow_linear(i, j) * turned[j];
    }
    T moved[3];
    ceres::AngleAxisRotatePoint(rotation, end, moved);
    for (int i = 0; i < 3; ++i) residual[i] = (moved[i] - target_(i)) * k_;
    return true;
  }

 private:
  RootChain r_;
  Vector3d target_;
  double k_;
};

struct JointsOptimum {
  NumericalOptimum summary;  // miss_distance, reach, iterations, timing
  double turn_rad = 0.0;
};

// The end's position for a hinge turn and root rotation (angle-axis).
Vector3d EndAt(const RootChain& r, double turn, const Vector3d& rotation) {
  const Vector3d end = EndAfterElbowTurn(
      r, Quaterniond(Eigen::AngleAxisd(turn, r.axis_in_elbow)));
  const double angle = rotation.norm();
  if (!(angle > 0.0)) return end;
  return Eigen::AngleAxisd(angle, rotation / angle) * end;
}

// Ceres' best over the hinge turn and the root's rotation toward `target`
// (root coordinates), from turns 0, +-pi/2, pi and the claim's full-weight
// turn and rotation (when given).
JointsOptimum MinimizeJoints(
    const VerifierOptions& options, const RootChain& r, const Vector3d& target,
    const std::optional<std::pair<double, Vector3d>>& claim_start) {
  const auto start_time = std::chrono::steady_clock::now();
  const double size = r.upper + r.lower;
  std::vector<std::pair<double, Vector3d>> starts;
  for (double turn : {0.0, 0.5 * kPi, kPi, -0.5 * kPi}) {
    const Vector3d end = EndAt(r, turn, Vector3d::Zero());
    Vector3d rotation = Vector3d::Zero();
    if (target.norm() > 0.0 && end.norm() > 0.0) {
      const Eigen::AngleAxisd align(Quaterniond::FromTwoVectors(end, target));
      rotation = align.axis() * align.angle();
    }
    starts.push_back({turn, rotation});
  }
  if (claim_start) starts.push_back(*claim_start);
  JointsOptimum best;
  best.summary.miss_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < starts.size(); ++i) {
    double turn = starts[i].first;
    std::array<double, 3> rotation{starts[i].second.x(), starts[i].second.y(),
                                   starts[i].second.z()};
    ceres::Problem problem;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<HingeAndRootResidual, 3, 1, 3>(
            new HingeAndRootResidual(r, target, size)),
        nullptr, &turn, rotation.data());
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.max_num_iterations = 200;
    solver.function_tolerance = 1e-20;
    solver.gradient_tolerance = 1e-20;
    solver.parameter_tolerance = 1e-15;
    solver.initial_trust_region_radius = 1.0;
    solver.logging_type = options.minimize.verbose
                              ? ceres::PER_MINIMIZER_ITERATION
                              : ceres::SILENT;
    solver.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    const Vector3d end =
        EndAt(r, turn, Vector3d(rotation[0], rotation[1], rotation[2]));
    const double miss = (end - target).norm();
    best.summary.total_iterations +=
        static_cast<int>(summary.iterations.size());
    if (miss < best.summary.miss_distance) {
      best.summary.miss_distance = miss;
      best.summary.reach = end.norm();
      best.summary.iterations = static_cast<int>(summary.iterations.size());
      best.summary.termination_type = summary.termination_type;
      best.summary.termination =
          ceres::TerminationTypeToString(summary.termination_type);
      best.summary.best_from_claim = claim_start && i + 1 == starts.size();
      best.turn_rad = turn;
    }
  }
  best.summary.starts = static_cast<int>(starts.size());
  best.summary.seconds = std::chrono::duration<double>(
                             std::chrono::steady_clock::now() - start_time)
                             .count();
  return best;
}

// The verifier's outcome table (joints_verifier.h) for a target at `d` from
// the root, and the reach of the pose it gives.
struct Expectation {
  Outcome outcome = Outcome::kUnspecified;
  EdgeClass edge_class = EdgeClass::kReached;
  double aim = 0.0;    // the (softened) distance aimed at
  double reach = 0.0;  // |end| of the pose, limits applied
  bool limits_unreachable = false;
};

struct Range {
  double d_min = 0.0;
  double d_max = 0.0;
};

Expectation Expect(const JointsCase& c, const RootChain& r, const Range& hinge,
                   double d, double tol) {
  Expectation e;
  e.aim = d;
  if (d > tol && c.soften > 0.0) e.aim = SoftDistance(c.soften, d, hinge.d_max);
  double reach;
  if (d <= tol) {
    e.edge_class = EdgeClass::kTargetAtRoot;
    reach = hinge.d_min;
  } else if (e.aim > hinge.d_max + tol) {
    e.edge_class = EdgeClass::kTooFar;
    reach = hinge.d_max;
  } else if (e.aim < hinge.d_min - tol) {
    e.edge_class = EdgeClass::kTooClose;
    reach = hinge.d_min;
  } else if (std::abs(e.aim - hinge.d_max) <= tol ||
             std::abs(e.aim - hinge.d_min) <= tol) {
    const bool stretched =
        std::abs(e.aim - hinge.d_max) <= std::abs(e.aim - hinge.d_min);
    e.edge_class =
        stretched ? EdgeClass::kSingularStretched : EdgeClass::kSingularFolded;
    reach = stretched ? hinge.d_max : hinge.d_min;
  } else {
    e.edge_class = EdgeClass::kReached;
    reach = e.aim;
  }
  e.outcome = OutcomeOf(e.edge_class);
  if (c.elbow_limits) {
    const double lo_limit =
        DistanceAtBend(r.upper, r.lower, c.elbow_limits->max_angle_rad);
    const double hi_limit =
        DistanceAtBend(r.upper, r.lower, c.elbow_limits->min_angle_rad);
    double lo = std::max(hinge.d_min, lo_limit);
    double hi = std::min(hinge.d_max, hi_limit);
    if (lo > hi) {
      e.limits_unreachable = true;
      lo = hi = lo_limit > hinge.d_max ? hinge.d_max : hinge.d_min;
    }
    const double limited = std::clamp(reach, lo, hi);
    if (std::abs(limited - reach) > tol) e.outcome = Outcome::kLimited;
    reach = limited;
  }
  e.reach = reach;
  return e;
}

}  // namespace

absl::Status ValidateJointsCase(const JointsCase& c) {
  const auto bad = [](std::string_view field, std::string_view rule) {
    return absl::InvalidArgumentError(text::Cat(field, " ", rule));
  };
  const std::pair<const char*, const Frame3*> frames[] = {
      {"root_joint", &c.root_joint},
      {"elbow_joint", &c.elbow_joint},
      {"end_joint", &c.end_joint}};
  for (const auto& [name, f] : frames) {
    if (!Bounded(f->x_axis) || !Bounded(f->y_axis) || !Bounded(f->z_axis) ||
        !Bounded(f->origin)) {
      return bad(name, "must be finite with magnitude <= 1e300");
    }
    const Matrix3d m = ToAffine(*f).linear;
    const Vector3d lengths(m.col(0).norm(), m.col(1).norm(), m.col(2).norm());
    if (!(lengths.minCoeff() >= 1.0 / kMaxMagnitude) ||
        !(std::abs((m * lengths.cwiseInverse().asDiagonal()).determinant()) >
          kJointsFrameSingularity)) {
      return bad(name, "must be invertible");
    }
  }
  const std::pair<const char*, const Vec3*> points[] = {
      {"target", &c.target}, {"pole", &c.pole}, {"elbow_axis", &c.elbow_axis}};
  for (const auto& [name, p] : points) {
    if (!Bounded(*p)) return bad(name, "must be finite");
  }
  if (ToEigen(c.elbow_axis).norm() == 0.0) {
    return bad("elbow_axis", "must be non-zero");
  }
  const RootChain r = ToRootChain(c);
  if (!(r.upper > 0.0) || !std::isfinite(r.upper)) {
    return bad("elbow_joint", "must not share root_joint's origin");
  }
  if (!IsSimilarity(r.elbow_linear, /*proper=*/true)) {
    return bad("elbow_joint",
               "must be a rotation and translation of root_joint times a "
               "positive uniform scale");
  }
  if (!(r.lower > 0.0) || !std::isfinite(r.lower)) {
    return bad("end_joint", "must not share elbow_joint's origin");
  }
  if (!(r.axis.cross(r.elbow / r.upper).norm() > kHingeParallelSine) ||
      !(r.axis.cross((r.end - r.elbow) / r.lower).norm() >
        kHingeParallelSine)) {
    return bad("elbow_axis", "must be parallel to neither bone");
  }
  if (!std::isfinite(c.twist_angle_rad)) {
    return bad("twist_angle", "must be finite");
  }
  const std::pair<const char*, double> unit_range[] = {
      {"weight", c.weight},
      {"soften", c.soften},
      {"end_rotation_weight", c.end_rotation_weight}};
  for (const auto& [name, v] : unit_range) {
    if (!(v >= 0.0 && v <= 1.0)) {
      return bad(name, text::Cat("must be in [0, 1], got ", Num(v)));
    }
  }
  if (!(c.tolerance >= 0.0 && c.tolerance <= kMaxMagnitude)) {
    return bad("tolerance", "must be finite and >= 0");
  }
  if (c.elbow_limits) {
    const HingeLimits& l = *c.elbow_limits;
    if (!(l.min_angle_rad >= 0.0 && l.min_angle_rad <= l.max_angle_rad &&
          l.max_angle_rad <= kPi)) {
      return bad("elbow_limits", "must satisfy 0 <= min <= max <= pi");
    }
    if (c.soften > 0.0) {
      return bad("elbow_limits", "cannot be combined with soften");
    }
  }
  if (c.end_rotation) {
    const Quat& q = *c.end_rotation;
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) ||
        !std::isfinite(q.w) ||
        (q.x == 0.0 && q.y == 0.0 && q.z == 0.0 && q.w == 0.0)) {
      return bad("end_rotation", "must be finite and non-zero");
    }
    if (!IsSimilarity(ToAffine(c.end_joint).linear, /*proper=*/false)) {
      return bad("end_rotation",
                 "needs end_joint to be a rotation times a uniform scale");
    }
  }
  return absl::OkStatus();
}

JointsChainLengths MeasureJointsChain(const JointsCase& c) {
  const RootChain r = ToRootChain(c);
  return {r.upper, r.lower, r.target.norm()};
}

Report VerifyJoints(const VerifierOptions& options, const JointsCase& c,
                    const JointsClaim& claim) {
  Report report;
  const auto fail = [&report](Check check, std::string message) {
    report.failures.push_back({check, std::move(message)});
  };
  if (absl::Status valid = ValidateJointsCase(c); !valid.ok()) {
    fail(Check::kCaseValid, std::string(valid.message()));
    return report;
  }
  {
    std::vector<std::string> bad;
    const auto check = [&](std::string_view name, double v) {
      if (!std::isfinite(v)) bad.push_back(text::Cat(name, "=", Num(v)));
    };
    const auto check3 = [&](std::string_view name, const Vec3& v) {
      check(text::Cat(name, ".x"), v.x);
      check(text::Cat(name, ".y"), v.y);
      check(text::Cat(name, ".z"), v.z);
    };
    const std::pair<const char*, const Quat*> quats[] = {
        {"root_correction", &claim.root_correction},
        {"elbow_correction", &claim.elbow_correction},
        {"end_correction", &claim.end_correction}};
    for (const auto& [name, q] : quats) {
      check3(name, {q->x, q->y, q->z});
      check(text::Cat(name, ".w"), q->w);
    }
    check3("elbow", claim.elbow);
    check3("end", claim.end);
    check("elbow_angle", claim.elbow_angle_rad);
    check("miss_distance", claim.miss_distance);
    check("soften_distance", claim.soften_distance);
    const std::pair<const char*, const Frame3*> frames[] = {
        {"root_joint", &claim.root_joint},
        {"elbow_joint", &claim.elbow_joint},
        {"end_joint", &claim.end_joint}};
    for (const auto& [name, f] : frames) {
      check3(text::Cat(name, ".x_axis"), f->x_axis);
      check3(text::Cat(name, ".y_axis"), f->y_axis);
      check3(text::Cat(name, ".z_axis"), f->z_axis);
      check3(text::Cat(name, ".origin"), f->origin);
    }
    if (!bad.empty()) {
      fail(Check::kFinite, text::Join(bad, ", "));
      return report;
    }
  }

  // quaternion.
  const std::pair<const char*, const Quat*> corrections[] = {
      {"root_correction", &claim.root_correction},
      {"elbow_correction", &claim.elbow_correction},
      {"end_correction", &claim.end_correction}};
  for (const auto& [name, q] : corrections) {
    const double length = ToEigen(*q).norm();
    if (std::abs(length - 1.0) > kQuaternionTolerance) {
      fail(Check::kQuaternion,
           text::Cat(name, " ", Text(*q), " has length ", Num(length),
                     ", not 1 (allowed ", Num(kQuaternionTolerance), ")"));
    } else if (!HasCanonicalSign(*q)) {
      fail(Check::kQuaternion,
           text::Cat(name, " ", Text(*q),
                     " breaks the sign rule (w >= 0; at w = 0 the first "
                     "non-zero of x, y, z positive)"));
    }
  }

  // frames: the claimed corrections applied as a skeleton composes joints.
  const Affine root = ToAffine(c.root_joint);
  const Affine elbow = ToAffine(c.elbow_joint);
  const Affine end = ToAffine(c.end_joint);
  const Affine root_after = root * Turn(claim.root_correction);
  const Affine elbow_after =
      root_after * (Inverse(root) * elbow) * Turn(claim.elbow_correction);
  const Affine end_before_end_turn = elbow_after * (Inverse(elbow) * end);
  const Affine end_after = end_before_end_turn * Turn(claim.end_correction);
  const double condition = ConditionNumber(root.linear);
  const double model_size = root.origin.cwiseAbs().maxCoeff() +
                            (elbow.origin - root.origin).norm() +
                            (end.origin - elbow.origin).norm();
  const double position_slack =
      kJointsRelativeTolerance * model_size * condition;
  {
    const std::pair<const char*, std::pair<const Affine*, const Frame3*>>
        frames[] = {{"root_joint", {&root_after, &claim.root_joint}},
                    {"elbow_joint", {&elbow_after, &claim.elbow_joint}},
                    {"end_joint", {&end_after, &claim.end_joint}}};
    for (const auto& [name, pair] : frames) {
      const Affine& expected = *pair.first;
      const Affine got = ToAffine(*pair.second);
      const double axes_error =
          (got.linear - expected.linear).cwiseAbs().maxCoeff();
      const double axes_slack = kJointsRelativeTolerance * condition *
                                expected.linear.cwiseAbs().maxCoeff();
      const double origin_error = (got.origin - expected.origin).norm();
      report.position_error = std::max(report.position_error, origin_error);
      if (axes_error > axes_slack || origin_error > position_slack) {
        fail(Check::kFrames,
             text::Cat(name, " is not the corrections applied: axes off by ",
                       Num(axes_error), " (allowed ", Num(axes_slack),
                       "), origin ", Text(got.origin), " for ",
                       Text(expected.origin), " (allowed ", Num(position_slack),
                       ")"));
      }
    }
    const std::pair<const char*, std::pair<Vec3, Vector3d>> points[] = {
        {"elbow", {claim.elbow, elbow_after.origin}},
        {"end", {claim.end, end_after.origin}}};
    for (const auto& [name, pair] : points) {
      const double error = (ToEigen(pair.first) - pair.second).norm();
      report.position_error = std::max(report.position_error, error);
      if (error > position_slack) {
        fail(Check::kFrames, text::Cat(name, " ", Text(ToEigen(pair.first)),
                                       " but the "
                                       "corrections put it at ",
                                       Text(pair.second), " (allowed ",
                                       Num(position_slack), ")"));
      }
    }
    report.relative_position_error = report.position_error / model_size;
  }

  // miss_distance, model space.
  {
    const double true_miss = (end_after.origin - ToEigen(c.target)).norm();
    const double slack = position_slack + 4.0 * kEps * ToEigen(c.target).norm();
    if (!(claim.miss_distance >= 0.0) ||
        std::abs(claim.miss_distance - true_miss) > slack) {
      fail(Check::kMissDistance,
           text::Cat("miss_distance ", Num(claim.miss_distance),
                     " but |end - target| = ", Num(true_miss), " (allowed ",
                     Num(slack), ")"));
    }
  }

  // Root coordinates.
  const RootChain r = ToRootChain(c);
  const Affine to_root = Inverse(root);
  const auto root_point = [&](const Vector3d& p) {
    return Vector3d(to_root.linear * (p - root.origin));
  };
  const double size = r.upper + r.lower;
  const double tol =
      c.tolerance > 0.0 ? c.tolerance : kDefaultRelativeTolerance * size;
  const double d = r.target.norm();
  const double root_slack = kJointsRelativeTolerance * size * condition;

  // elbow_angle, of the returned (weighted) pose.
  {
    const Vector3d e = root_point(elbow_after.origin);
    const Vector3d n = root_point(end_after.origin);
    const double bend = AngleBetween(e, n - e);
    if (!(claim.elbow_angle_rad >= 0.0 && claim.elbow_angle_rad <= kPi) ||
        std::abs(claim.elbow_angle_rad - bend) > kJointsAngleTolerance) {
      fail(Check::kElbowAngle,
           text::Cat("elbow_angle ", Num(claim.elbow_angle_rad),
                     " but the corrected bones bend by ", Num(bend),
                     " in root coordinates (allowed ",
                     Num(kJointsAngleTolerance), ")"));
    }
  }

  // hinge_axis: a turn about unit(h) only.
  {
    const Vector3d v = ToEigen(claim.elbow_correction).vec();
    const double off_axis = Perpendicular(v, r.axis_in_elbow).norm();
    if (off_axis > kQuaternionTolerance) {
      fail(Check::kHingeAxis,
           text::Cat("elbow_correction ", Text(claim.elbow_correction),
                     " turns about ", Text(v.normalized()),
                     ", not the hinge axis ", Text(r.axis_in_elbow),
                     " (off by ", Num(off_axis), ")"));
    }
  }

  // weight: the full-weight corrections.
  std::optional<Quaterniond> full_root;
  std::optional<Quaterniond> full_elbow;
  double weight_factor = 1.0;  // allowances of the full-weight pose grow
  if (c.weight == 0.0) {
    for (const auto& [name, q] : corrections) {
      if (!IsIdentity(*q)) {
        fail(Check::kWeight, text::Cat("weight 0 but ", name, " ", Text(*q),
                                       " is not the identity"));
      }
    }
  } else if (c.weight == 1.0) {
    full_root = ToEigen(claim.root_correction).normalized();
    full_elbow = ToEigen(claim.elbow_correction).normalized();
  } else {
    const std::pair<const char*, std::optional<Quaterniond>*> targets[] = {
        {"root_correction", &full_root}, {"elbow_correction", &full_elbow}};
    const Quat* claimed[] = {&claim.root_correction, &claim.elbow_correction};
    for (int i = 0; i < 2; ++i) {
      Quaterniond q = ToEigen(*claimed[i]).normalized();
      if (q.w() < 0.0) q.coeffs() = -q.coeffs();
      *targets[i].second = FullWeight(q, c.weight);
      if (!*targets[i].second) {
        fail(Check::kWeight,
             text::Cat(targets[i].first, " ", Text(*claimed[i]),
                       " is no normalised interpolation by weight ",
                       Num(c.weight), " from the identity"));
      }
    }
    weight_factor = 1.0 / c.weight;
    if (c.weight < kMinReconstructWeight) {
      full_root.reset();
      full_elbow.reset();
    }
  }

  // The verifier's reach: the hinge's range and the optimum, by Ceres.
  const Vector3d far_direction =
      d > 0.0 ? Vector3d(r.target / d) : Vector3d(r.elbow / r.upper);
  const double far_distance = 2.0 * size;
  Range hinge;
  hinge.d_max =
      far_distance -
      MinimizeJoints(options, r, far_direction * far_distance, std::nullopt)
          .summary.miss_distance;
  hinge.d_min = MinimizeJoints(options, r, Vector3d::Zero(), std::nullopt)
                    .summary.miss_distance;
  const Expectation expected = Expect(c, r, hinge, d, tol);
  report.edge_class = expected.edge_class;
  report.geometric_class = expected.edge_class;
  report.expected_outcome = expected.outcome;
  report.geometry.distance = d;
  report.geometry.sum = hinge.d_max;
  report.geometry.difference = hinge.d_min;
  report.geometry.tolerance = tol;
  report.expected_soften_distance = d > tol ? d - expected.aim : 0.0;

  // outcome, with the decision band.
  {
    const double band = kJointsDecisionRelative * (size + d);
    bool matches = false;
    for (double shift : {0.0, -band, band}) {
      const Expectation e = Expect(c, r, hinge, std::max(0.0, d + shift), tol);
      matches |= e.outcome == claim.outcome;
      Range wider = hinge;
      wider.d_max += shift;
      wider.d_min -= shift;
      matches |= Expect(c, r, wider, d, tol).outcome == claim.outcome;
    }
    if (!matches) {
      fail(Check::kOutcome,
           text::Cat("outcome ", OutcomeName(claim.outcome), " but expected ",
                     OutcomeName(expected.outcome), " (d = ", Num(d),
                     ", hinge reach [", Num(hinge.d_min), ", ",
                     Num(hinge.d_max), "], tol ", Num(tol), ")"));
    }
  }

  // soften.
  {
    const double slack = 8.0 * kEps * (d + size) * condition;
    if (std::abs(claim.soften_distance - report.expected_soften_distance) >
        slack) {
      fail(Check::kSoften,
           text::Cat("soften_distance ", Num(claim.soften_distance),
                     " but expected ", Num(report.expected_soften_distance),
                     " (allowed ", Num(slack), ")"));
    }
  }

  // end_rotation.
  {
    const double end_weight = c.weight * c.end_rotation_weight;
    if (!c.end_rotation) {
      if (!IsIdentity(claim.end_correction)) {
        fail(Check::kEndRotation,
             text::Cat("no end_rotation but end_correction ",
                       Text(claim.end_correction), " is not the identity"));
      }
    } else {
      const Quaterniond current(RotationFactor(end_before_end_turn.linear));
      const Quaterniond goal = ToEigen(*c.end_rotation).normalized();
      const Quaterniond expected_turn =
          Quaterniond::Identity().slerp(end_weight, current.conjugate() * goal);
      const double off =
          RotationAngle(expected_turn, ToEigen(claim.end_correction));
      if (off > kEndRotationTolerance) {
        fail(Check::kEndRotation,
             text::Cat("end_correction ", Text(claim.end_correction), " is ",
                       Num(off), " rad from the turn by ", Num(end_weight),
                       " toward end_rotation (allowed ",
                       Num(kEndRotationTolerance), ")"));
      }
      if (end_weight == 1.0) {
        const double miss_angle =
            RotationAngle(Quaterniond(RotationFactor(end_after.linear)), goal);
        if (miss_angle > kEndRotationTolerance) {
          fail(Check::kEndRotation,
               text::Cat("the corrected end joint's rotation is ",
                         Num(miss_angle), " rad from end_rotation"));
        }
      }
    }
  }

  if (!full_root || !full_elbow) {
    report.optimum.miss_distance = 0.0;
    return report;
  }

  // The full-weight pose in root coordinates.
  const Eigen::Matrix3d root_turn = full_root->toRotationMatrix();
  const Vector3d end_bent = EndAfterElbowTurn(r, *full_elbow);
  const Vector3d elbow_full = root_turn * r.elbow;
  const Vector3d end_full = root_turn * end_bent;
  const double slack = root_slack * weight_factor;
  const double angle_slack = kJointsAngleTolerance * weight_factor;
  const Vector3d aimed =
      d > 0.0 ? Vector3d(r.target * (expected.aim / d)) : Vector3d(r.target);

  // hinge_axis: the opening branch.
  {
    const double opening =
        r.axis.dot((-r.elbow).cross(end_bent - r.elbow)) / size;
    if (opening < -slack / size) {
      fail(Check::kHingeAxis,
           text::Cat("the full-weight pose is on the closing branch: a . "
                     "((root - elbow) x (end - elbow)) = ",
                     Num(opening * size)));
    }
  }

  // optimality and reached_miss.
  {
    const Eigen::AngleAxisd claim_rotation(*full_root);
    const Eigen::AngleAxisd claim_turn(*full_elbow);
    const double turn =
        claim_turn.angle() *
        (claim_turn.axis().dot(r.axis_in_elbow) < 0.0 ? -1.0 : 1.0);
    const JointsOptimum best = MinimizeJoints(
        options, r, aimed,
        std::make_pair(
            turn, Vector3d(claim_rotation.axis() * claim_rotation.angle())));
    report.optimum = best.summary;
    const double miss = (end_full - aimed).norm();
    const double optimum = c.elbow_limits
                               ? std::abs(expected.aim - expected.reach)
                               : best.summary.miss_distance;
    report.miss_gap = miss - optimum;
    report.relative_miss_gap = report.miss_gap / size;
    if (d > tol && miss > optimum + slack) {
      fail(Check::kOptimality,
           text::Cat("the full-weight end misses the ",
                     c.soften > 0.0 ? "softened " : "", "target by ", Num(miss),
                     ", the verifier's optimum by ", Num(optimum), " (allowed ",
                     Num(slack), ")"));
    }
    if ((claim.outcome == Outcome::kReached ||
         claim.outcome == Outcome::kReachedSingular) &&
        miss > tol + slack) {
      fail(Check::kReachedMiss,
           text::Cat(OutcomeName(claim.outcome),
                     " but the full-weight end "
                     "misses by ",
                     Num(miss), " > tolerance ", Num(tol)));
    }
  }

  // closest_pose.
  if (d > tol) {
    const Vector3d u = r.target / d;
    const double off_ray = (end_full - u * end_full.norm()).norm();
    if (off_ray > slack) {
      fail(Check::kClosestPose,
           text::Cat("the full-weight end ", Text(end_full), " is ",
                     Num(off_ray), " off the root -> target ray"));
    }
    const double reach_error = std::abs(end_full.norm() - expected.reach);
    if (reach_error > slack + tol && !c.elbow_limits) {
      fail(Check::kClosestPose,
           text::Cat("the full-weight end is ", Num(end_full.norm()),
                     " from the root, expected ", Num(expected.reach)));
    }
  } else {
    if (std::abs(end_full.norm() - hinge.d_min) > slack + tol &&
        !c.elbow_limits) {
      fail(Check::kClosestPose,
           text::Cat("target at the root but the end is ", Num(end_full.norm()),
                     " from it, not d_min ", Num(hinge.d_min)));
    }
    if (r.pole.norm() > 0.0) {
      const double off = AngleBetween(elbow_full, r.pole);
      if (off > angle_slack) {
        fail(Check::kClosestPose,
             text::Cat("target at the root but the upper bone is ", Num(off),
                       " rad from the pole's direction"));
      }
    }
  }

  // limits.
  if (c.elbow_limits) {
    const double bend = AngleBetween(elbow_full, end_full - elbow_full);
    const HingeLimits& l = *c.elbow_limits;
    if (!expected.limits_unreachable &&
        (bend < l.min_angle_rad - angle_slack ||
         bend > l.max_angle_rad + angle_slack)) {
      fail(Check::kLimits,
           text::Cat("the full-weight bend ", Num(bend), " is outside [",
                     Num(l.min_angle_rad), ", ", Num(l.max_angle_rad), "]"));
    }
    if (claim.outcome == Outcome::kLimited) {
      const bool at_limit =
          expected.limits_unreachable
              ? std::abs(end_full.norm() - expected.reach) <= slack
              : std::abs(bend - l.min_angle_rad) <= angle_slack ||
                    std::abs(bend - l.max_angle_rad) <= angle_slack;
      if (!at_limit) {
        fail(Check::kLimits, text::Cat("LIMITED but the full-weight bend ",
                                       Num(bend), " is at neither limit"));
      }
    }
  }

  // pole_plane: the pole's half-plane turned by the twist.
  if (d > tol) {
    const Vector3d u = r.target / d;
    const double pole_sine =
        r.pole.norm() > 0.0 ? Perpendicular(r.pole, u).norm() / r.pole.norm()
                            : 0.0;
    if (pole_sine > kPoleLineSine * kPoleRuleMargin) {
      const Vector3d w0 = Perpendicular(r.pole, u).normalized();
      const Vector3d w = Eigen::AngleAxisd(c.twist_angle_rad, u) * w0;
      const Vector3d offset = Perpendicular(elbow_full, u);
      const double elbow_sine = offset.norm() / elbow_full.norm();
      Vector3d side = Vector3d::Zero();
      std::string what;
      double allowed = angle_slack;
      if (elbow_sine > kStraightSine * kPoleRuleMargin * kPoleRuleMargin) {
        side = offset.normalized();
        what = "the elbow's offset from the root -> target line";
        allowed += slack / offset.norm();
      } else if (elbow_sine <= kStraightSine) {
        const Vector3d bend_side = (root_turn * r.axis).cross(u);
        if (bend_side.norm() > kHingeParallelSine) {
          side = bend_side.normalized();
          what = "the straight limb's bend side (hinge axis x u)";
        }
      }
      if (!what.empty()) {
        const double off = AngleBetween(side, w);
        if (off > allowed) {
          fail(Check::kPolePlane,
               text::Cat(what, " ", Text(side), " is ", Num(off),
                         " rad from the pole's side turned by the twist ",
                         Text(w), " (allowed ", Num(allowed), ")"));
        }
      }
    } else if (pole_sine <= kPoleLineSine / kPoleRuleMargin) {
      // Degenerate: the twist times the smallest turn of the end onto u.
      if (AngleBetween(end_bent, u) < kPi - kHalfTurnMargin) {
        const Quaterniond expected_root =
            Quaterniond(Eigen::AngleAxisd(c.twist_angle_rad, u)) *
            Quaterniond::FromTwoVectors(end_bent, u);
        const double off = RotationAngle(expected_root, *full_root);
        if (off > angle_slack) {
          fail(Check::kPolePlane,
               text::Cat("degenerate pole: the root's full-weight correction "
                         "is ",
                         Num(off),
                         " rad from the twist times the "
                         "smallest turn of the end onto the target ray"));
        }
      }
    }
  }
  return report;
}

}  // namespace ik::verify
