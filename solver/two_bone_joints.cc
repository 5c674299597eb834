// Two-bone IK on joint frames: the chain in root coordinates, the hinge solved
// on its circle, the root turn from frames, then weight and end rotation; see
// two_bone_joints.h for the rules.
#include "ik/two_bone_joints.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>

#include "ik/reach_shaping.h"
#include "ik/two_bone_solver.h"
#include "solver/vec3_math.h"

namespace ik {
namespace {

using internal::Add;
using internal::Cross;
using internal::DistanceAtBend;
using internal::Dot;
using internal::MaxAbs;
using internal::Norm;
using internal::Scale;
using internal::Sub;
using internal::Unit;

constexpr double kPi = std::numbers::pi;

// --- 3x3 matrices, by columns ------------------------------------------------

struct Mat3 {
  Vec3 c0, c1, c2;
};

Vec3 Apply(const Mat3& m, Vec3 v) {
  return Add(Add(Scale(m.c0, v.x), Scale(m.c1, v.y)), Scale(m.c2, v.z));
}

Mat3 Multiply(const Mat3& a, const Mat3& b) {
  return {Apply(a, b.c0), Apply(a, b.c1), Apply(a, b.c2)};
}

Mat3 ScaleMat(const Mat3& m, double k) {
  return {Scale(m.c0, k), Scale(m.c1, k), Scale(m.c2, k)};
}

Mat3 Transpose(const Mat3& m) {
  return {{m.c0.x, m.c1.x, m.c2.x},
          {m.c0.y, m.c1.y, m.c2.y},
          {m.c0.z, m.c1.z, m.c2.z}};
}

double Determinant(const Mat3& m) { return Dot(m.c0, Cross(m.c1, m.c2)); }

// The inverse of m with determinant det != 0: the adjugate's columns are the
// rows' cross products.
Mat3 InverseWithDeterminant(const Mat3& m, double det) {
  const Mat3 rows_of_inverse{Cross(m.c1, m.c2), Cross(m.c2, m.c0),
                             Cross(m.c0, m.c1)};
  return ScaleMat(Transpose(rows_of_inverse), 1.0 / det);
}

Mat3 LinearPart(const Frame3& f) { return {f.x_axis, f.y_axis, f.z_axis}; }

double MaxAbsEntry(const Mat3& m) {
  return std::max({MaxAbs(m.c0), MaxAbs(m.c1), MaxAbs(m.c2)});
}

// A frame's linear part factored as unit columns times their lengths, so
// that its inverse neither overflows nor underflows in between:
// m = unit * diag(lengths), m^-1 = diag(1 / lengths) * unit^-1.
struct FactoredFrame {
  Mat3 unit;
  Vec3 lengths;
  double unit_determinant = 0.0;  // the volume of the unit axes
};

FactoredFrame Factor(const Mat3& m) {
  FactoredFrame f;
  f.lengths = {Norm(m.c0), Norm(m.c1), Norm(m.c2)};
  if (!(std::min({f.lengths.x, f.lengths.y, f.lengths.z}) >=
        1.0 / kMaxMagnitude)) {
    return f;  // unit_determinant 0: not invertible
  }
  f.unit = {Scale(m.c0, 1.0 / f.lengths.x), Scale(m.c1, 1.0 / f.lengths.y),
            Scale(m.c2, 1.0 / f.lengths.z)};
  f.unit_determinant = Determinant(f.unit);
  return f;
}

bool IsInvertible(const FactoredFrame& f) {
  return std::abs(f.unit_determinant) > kFrameSingularityThreshold;
}

Mat3 Inverse(const FactoredFrame& f) {
  const Mat3 u = InverseWithDeterminant(f.unit, f.unit_determinant);
  // Row i of the inverse is row i of u^-1 divided by length i.
  const Mat3 rows = Transpose(u);
  return Transpose(Mat3{Scale(rows.c0, 1.0 / f.lengths.x),
                        Scale(rows.c1, 1.0 / f.lengths.y),
                        Scale(rows.c2, 1.0 / f.lengths.z)});
}

// True when m is a rotation times a uniform scale to kJointRigidityTolerance
// (m^T m = k I), with det m > 0 when `proper` (det != 0 otherwise).
bool IsSimilarity(const Mat3& m, bool proper) {
  const double largest = MaxAbsEntry(m);
  if (!(largest > 0.0)) return false;
  const Mat3 n = ScaleMat(m, 1.0 / largest);
  const std::array<Vec3, 3> c{n.c0, n.c1, n.c2};
  const double k = (Dot(c[0], c[0]) + Dot(c[1], c[1]) + Dot(c[2], c[2])) / 3.0;
  if (!(k > 0.0)) return false;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double g = Dot(c[i], c[j]) - (i == j ? k : 0.0);
      if (!(std::abs(g) <= kJointRigidityTolerance * k)) return false;
    }
  }
  const double det = Determinant(n);
  return proper ? det > 0.0 : det != 0.0;
}

// --- Quaternions -------------------------------------------------------------

Quat Multiply(const Quat& a, const Quat& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
          a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

Quat Conjugate(const Quat& q) { return {-q.x, -q.y, -q.z, q.w}; }

Quat Negate(const Quat& q) { return {-q.x, -q.y, -q.z, -q.w}; }

// Unit, w >= 0, and at w = 0 the first non-zero of x, y, z positive; the
// identity for the zero quaternion (which the solver never forms).
Quat Canonical(Quat q) {
  const double m =
      std::max({std::abs(q.x), std::abs(q.y), std::abs(q.z), std::abs(q.w)});
  if (!(m > 0.0)) return {};
  q = {q.x / m, q.y / m, q.z / m, q.w / m};
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  q = {q.x / n, q.y / n, q.z / n, q.w / n};
  const double first_vector = q.x != 0.0 ? q.x : q.y != 0.0 ? q.y : q.z;
  if (q.w < 0.0 || (q.w == 0.0 && first_vector < 0.0)) q = Negate(q);
  return q;
}

// Rotation about unit `axis` by `angle_rad`, right-handed.
Quat FromAxisAngle(Vec3 axis, double angle_rad) {
  const double s = std::sin(0.5 * angle_rad);
  return {axis.x * s, axis.y * s, axis.z * s, std::cos(0.5 * angle_rad)};
}

// The rotation matrix of unit q (Hamilton, active: R(q) v = q v q*).
Mat3 ToMatrix(const Quat& q) {
  const double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const double wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  return {{1.0 - 2.0 * (yy + zz), 2.0 * (xy + wz), 2.0 * (xz - wy)},
          {2.0 * (xy - wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz + wx)},
          {2.0 * (xz + wy), 2.0 * (yz - wx), 1.0 - 2.0 * (xx + yy)}};
}

// The quaternion of rotation matrix r (orthonormal, det +1), by the largest
// of the four diagonal combinations (Shepperd), so no square root is of a
// small difference.
Quat FromMatrix(const Mat3& r) {
  // m[row][col]
  const double m00 = r.c0.x, m10 = r.c0.y, m20 = r.c0.z;
  const double m01 = r.c1.x, m11 = r.c1.y, m21 = r.c1.z;
  const double m02 = r.c2.x, m12 = r.c2.y, m22 = r.c2.z;
  const double trace = m00 + m11 + m22;
  Quat q;
  if (trace >= std::max({m00, m11, m22})) {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    q = {(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s};
  } else if (m00 >= m11 && m00 >= m22) {
    const double s = 2.0 * std::sqrt(1.0 + m00 - m11 - m22);
    q = {0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s};
  } else if (m11 >= m22) {
    const double s = 2.0 * std::sqrt(1.0 + m11 - m00 - m22);
    q = {(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m22 - m00 - m11);
    q = {(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s};
  }
  return Canonical(q);
}

// The rotation taking the orthonormal pair (u0, w0) onto (u1, w1).
Quat FromFrames(Vec3 u0, Vec3 w0, Vec3 u1, Vec3 w1) {
  const Mat3 before{u0, w0, Cross(u0, w0)};
  const Mat3 after{u1, w1, Cross(u1, w1)};
  return FromMatrix(Multiply(after, Transpose(before)));
}

// The smallest rotation taking unit a onto unit b, through their half-way
// direction. When they are within 2 * kPoleLineThreshold radians of
// opposite (where that direction is lost) a half turn about `perpendicular`
// (unit, normal to a) first, then the smallest rotation from -a.
Quat FromVectors(Vec3 a, Vec3 b, Vec3 perpendicular) {
  const Vec3 sum = Add(a, b);
  if (Norm(sum) <= 2.0 * kPoleLineThreshold) {
    const Quat half_turn{perpendicular.x, perpendicular.y, perpendicular.z,
                         0.0};
    return Multiply(FromVectors(Scale(a, -1.0), b, perpendicular), half_turn);
  }
  const Vec3 half = Unit(sum);
  const Vec3 axis = Cross(a, half);
  return Canonical({axis.x, axis.y, axis.z, Dot(a, half)});
}

// Normalised linear interpolation from the identity by `weight`, after
// making q's w non-negative (the shortest way round).
Quat NlerpFromIdentity(Quat q, double weight) {
  if (q.w < 0.0) q = Negate(q);
  if (weight >= 1.0) return Canonical(q);
  const double keep = 1.0 - weight;
  return Canonical(
      {weight * q.x, weight * q.y, weight * q.z, keep + weight * q.w});
}

// Spherical interpolation from the identity by `weight` on the shortest arc.
Quat SlerpFromIdentity(Quat q, double weight) {
  q = Canonical(q);
  const Vec3 v{q.x, q.y, q.z};
  const double s = Norm(v);
  if (!(s > 0.0)) return {};
  const double angle_rad = 2.0 * std::atan2(s, q.w);
  return Canonical(FromAxisAngle(Scale(v, 1.0 / s), weight * angle_rad));
}

// The proper rotation factor of invertible m: the orthogonal factor of its
// polar decomposition m = U P (Newton's iteration U <- (U + U^-T) / 2),
// negated when det m < 0. For m = k * rotation it is that rotation (or its
// negation under a mirror) at once.
Mat3 RotationFactor(const Mat3& m) {
  Mat3 u = ScaleMat(m, 1.0 / MaxAbsEntry(m));
  for (int i = 0; i < 50; ++i) {
    const double det = Determinant(u);
    const Mat3 inverse_transpose = Transpose(InverseWithDeterminant(u, det));
    // Scaling by |det|^(-1/3) first makes the iteration converge in a few
    // steps from any start.
    const double g = std::cbrt(std::abs(det));
    const Mat3 next{
        Scale(Add(Scale(u.c0, 1.0 / g), Scale(inverse_transpose.c0, g)), 0.5),
        Scale(Add(Scale(u.c1, 1.0 / g), Scale(inverse_transpose.c1, g)), 0.5),
        Scale(Add(Scale(u.c2, 1.0 / g), Scale(inverse_transpose.c2, g)), 0.5)};
    const double change = MaxAbsEntry(
        Mat3{Sub(next.c0, u.c0), Sub(next.c1, u.c1), Sub(next.c2, u.c2)});
    u = next;
    if (change <= 1e-15) break;
  }
  if (Determinant(u) < 0.0) u = ScaleMat(u, -1.0);
  return u;
}

// --- The chain in root coordinates -------------------------------------------

// Everything the solve needs, in the root joint's coordinates (the root at
// the origin) unless a name says otherwise.
struct Chain {
  Mat3 root_linear;    // model space
  Mat3 root_inverse;   // of root_linear
  Mat3 elbow_linear;   // elbow joint's linear part, root coordinates (L)
  Mat3 elbow_inverse;  // of the elbow joint's model linear part
  Vec3 elbow;          // e
  Vec3 end;            // n
  Vec3 end_in_elbow;   // the end's origin in elbow_joint's space
  Vec3 target;
  Vec3 pole;
  Vec3 axis_in_elbow;  // unit hinge axis, elbow_joint's space
  Vec3 axis;           // unit hinge axis, root coordinates (a)
};

// The chain of a request whose frames are finite and invertible and whose
// elbow axis is finite and non-zero.
Chain ToRootCoordinates(const JointsRequest& request) {
  Chain c;
  c.root_linear = LinearPart(request.root_joint);
  c.root_inverse = Inverse(Factor(c.root_linear));
  const Vec3 origin = request.root_joint.origin;
  const auto to_root = [&](Vec3 p) {
    return Apply(c.root_inverse, Sub(p, origin));
  };
  const Mat3 elbow_model = LinearPart(request.elbow_joint);
  c.elbow_linear = Multiply(c.root_inverse, elbow_model);
  c.elbow_inverse = Inverse(Factor(elbow_model));
  c.elbow = to_root(request.elbow_joint.origin);
  c.end = to_root(request.end_joint.origin);
  c.end_in_elbow = Apply(c.elbow_inverse, Sub(request.end_joint.origin,
                                              request.elbow_joint.origin));
  c.target = to_root(request.target);
  c.pole = to_root(request.pole);
  c.axis_in_elbow = Unit(request.elbow_axis);
  c.axis = Unit(Apply(c.elbow_linear, c.axis_in_elbow));
  return c;
}

// The end in root coordinates after the elbow turns by `elbow_turn` (its own
// correction), through the elbow's exact local transform.
Vec3 EndAfterElbowTurn(const Chain& c, const Quat& elbow_turn) {
  return Add(c.elbow, Apply(c.elbow_linear,
                            Apply(ToMatrix(elbow_turn), c.end_in_elbow)));
}

// The hinge's circle: the end turns about the axis line through the elbow.
struct Hinge {
  double axial = 0.0;        // h = n . a, constant as the hinge turns
  double root_radius = 0.0;  // rho, the root's distance from the axis line
  double end_radius = 0.0;   // r, the end's distance from the axis line
  // The input pose's angle from the elbow's radial direction e_perp to the
  // end's v_perp, right-handed about a; 0 is the hinge's straightest pose.
  double input_angle_rad = 0.0;
  double d_min = 0.0;
  double d_max = 0.0;
};

Hinge HingeOf(const Chain& c) {
  const Vec3 lower = Sub(c.end, c.elbow);
  const Vec3 elbow_radial = Sub(c.elbow, Scale(c.axis, Dot(c.elbow, c.axis)));
  const Vec3 end_radial = Sub(lower, Scale(c.axis, Dot(lower, c.axis)));
  Hinge h;
  h.axial = Dot(c.end, c.axis);
  h.root_radius = Norm(elbow_radial);
  h.end_radius = Norm(end_radial);
  const Vec3 p = Unit(elbow_radial), q = Unit(end_radial);
  h.input_angle_rad = std::atan2(Dot(c.axis, Cross(p, q)), Dot(p, q));
  h.d_max = std::hypot(h.axial, h.root_radius + h.end_radius);
  h.d_min = std::hypot(h.axial, std::abs(h.root_radius - h.end_radius));
  return h;
}

// The hinge angle (as Hinge::input_angle_rad) on the opening branch, in
// [-pi, 0], at which the end is `distance` from the root; distance within
// [d_min, d_max] up to rounding. In units of rho + r so nothing overflows.
double AngleForDistance(const Hinge& h, double distance) {
  const double unit = h.root_radius + h.end_radius;
  const double rho = h.root_radius / unit, r = h.end_radius / unit;
  const double d = distance / unit, axial = h.axial / unit;
  // (rho + r)^2 - q^2 with q the in-plane distance: 1 - (d^2 - axial^2).
  const double shortfall = 1.0 - (d - axial) * (d + axial);
  const double cosine =
      std::clamp(1.0 - shortfall / (2.0 * rho * r), -1.0, 1.0);
  return -std::acos(cosine);
}

// Newton's method on the hinge turn `turn_rad` (from the input pose) so that
// the end, moved through the elbow's exact transform, is `distance` from the
// root: the circle model above is exact for a rigid elbow frame, and this
// removes the up to ~1e-6 relative error of one rigid only to
// kJointRigidityTolerance. A step is kept only when it lowers the residual,
// so a pose already exact to rounding stays as it is. In units of `size`.
double RefineTurn(const Chain& c, double turn_rad, double distance,
                  double size) {
  const double k = 1.0 / size;
  const double aim = distance * k;
  // |end|^2 - aim^2 and its slope, scaled.
  const auto residual = [&](double t, double* slope) {
    const Vec3 turned =
        Apply(ToMatrix(FromAxisAngle(c.axis_in_elbow, t)), c.end_in_elbow);
    const Vec3 end = Scale(Add(c.elbow, Apply(c.elbow_linear, turned)), k);
    const Vec3 velocity =
        Scale(Apply(c.elbow_linear, Cross(c.axis_in_elbow, turned)), k);
    *slope = 2.0 * Dot(end, velocity);
    return Dot(end, end) - aim * aim;
  };
  double slope;
  double f = residual(turn_rad, &slope);
  for (int i = 0; i < 4 && slope != 0.0; ++i) {
    const double next = turn_rad - f / slope;
    double next_slope;
    const double next_f = residual(next, &next_slope);
    if (!(std::abs(next_f) < std::abs(f))) break;
    turn_rad = next;
    f = next_f;
    slope = next_slope;
  }
  return turn_rad;
}

// The angle in (-pi, pi] equal to `angle_rad` modulo 2 pi.
double Wrap(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// --- Validation --------------------------------------------------------------

std::string FormatValue(double value) {
  std::array<char, 32> buffer;
  const auto result =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string FormatVec(Vec3 v) {
  return "(" + FormatValue(v.x) + ", " + FormatValue(v.y) + ", " +
         FormatValue(v.z) + ")";
}

std::string FormatFrame(const Frame3& f) {
  return "{x_axis " + FormatVec(f.x_axis) + ", y_axis " + FormatVec(f.y_axis) +
         ", z_axis " + FormatVec(f.z_axis) + ", origin " + FormatVec(f.origin) +
         "}";
}

bool Bounded(double v) {
  return std::isfinite(v) && std::abs(v) <= kMaxMagnitude;
}
bool Bounded(Vec3 v) { return Bounded(v.x) && Bounded(v.y) && Bounded(v.z); }
bool Bounded(const Mat3& m) {
  return Bounded(m.c0) && Bounded(m.c1) && Bounded(m.c2);
}

JointsInputError Error(std::string field, std::string rule, std::string value) {
  std::string message = field + " " + rule + ", got " + value;
  return {std::move(field), std::move(message)};
}

std::optional<JointsInputError> CheckFrame(const char* field, const Frame3& f) {
  if (!Bounded(f.x_axis) || !Bounded(f.y_axis) || !Bounded(f.z_axis) ||
      !Bounded(f.origin)) {
    return Error(field, "must be finite with magnitude <= 1e300",
                 FormatFrame(f));
  }
  if (!IsInvertible(Factor(LinearPart(f)))) {
    return Error(field, "must be invertible (axes of non-zero volume)",
                 FormatFrame(f));
  }
  return std::nullopt;
}

std::optional<JointsInputError> CheckUnitRange(const char* field, double v) {
  if (v >= 0.0 && v <= 1.0) return std::nullopt;
  return Error(field, "must be in [0, 1]", FormatValue(v));
}

}  // namespace

std::optional<JointsInputError> ValidateJointsRequest(
    const JointsRequest& request) {
  static_assert(kMaxMagnitude == 1e300, "update the rule texts");
  if (auto e = CheckFrame("root_joint", request.root_joint)) return e;
  if (auto e = CheckFrame("elbow_joint", request.elbow_joint)) return e;
  if (auto e = CheckFrame("end_joint", request.end_joint)) return e;
  if (!Bounded(request.target)) {
    return Error("target", "must be finite with magnitude <= 1e300",
                 FormatVec(request.target));
  }
  if (!Bounded(request.pole)) {
    return Error("pole", "must be finite with magnitude <= 1e300",
                 FormatVec(request.pole));
  }
  if (!Bounded(request.elbow_axis) || MaxAbs(request.elbow_axis) == 0.0) {
    return Error("elbow_axis", "must be finite and non-zero",
                 FormatVec(request.elbow_axis));
  }

  const Chain c = ToRootCoordinates(request);
  const Vec3 upper = c.elbow, lower = Sub(c.end, c.elbow);
  if (!Bounded(c.elbow) || !Bounded(c.end) || !Bounded(c.elbow_linear) ||
      !Bounded(c.end_in_elbow) || !Bounded(lower)) {
    return Error("elbow_joint",
                 "must give a chain within magnitude 1e300 in root_joint's "
                 "coordinates",
                 FormatFrame(request.elbow_joint));
  }
  if (!Bounded(c.target) || !Bounded(c.pole)) {
    const bool target = !Bounded(c.target);
    return Error(target ? "target" : "pole",
                 "must be within magnitude 1e300 in root_joint's coordinates",
                 FormatVec(target ? request.target : request.pole));
  }
  if (MaxAbs(upper) == 0.0) {
    return Error("elbow_joint",
                 "must not share root_joint's origin (zero-length upper bone)",
                 FormatVec(request.elbow_joint.origin));
  }
  if (!IsSimilarity(c.elbow_linear, /*proper=*/true)) {
    return Error("elbow_joint",
                 "must be a rotation and translation of root_joint times a "
                 "positive uniform scale (to 1e-6 relative)",
                 FormatFrame(request.elbow_joint));
  }
  if (MaxAbs(lower) == 0.0) {
    return Error("end_joint",
                 "must not share elbow_joint's origin (zero-length lower bone)",
                 FormatVec(request.end_joint.origin));
  }
  if (!(Norm(Cross(c.axis, Unit(upper))) > kHingeParallelThreshold) ||
      !(Norm(Cross(c.axis, Unit(lower))) > kHingeParallelThreshold)) {
    return Error("elbow_axis",
                 "must be parallel to neither bone (sine of the angle > 1e-6)",
                 FormatVec(request.elbow_axis));
  }
  if (!std::isfinite(request.twist_angle_rad)) {
    return Error("twist_angle", "must be finite",
                 FormatValue(request.twist_angle_rad));
  }
  if (auto e = CheckUnitRange("weight", request.weight)) return e;
  if (auto e = CheckUnitRange("soften", request.soften)) return e;
  if (!(request.tolerance >= 0.0 && request.tolerance <= kMaxMagnitude)) {
    return Error("tolerance", "must be finite, >= 0 and <= 1e300",
                 FormatValue(request.tolerance));
  }
  if (request.elbow_limits) {
    const HingeLimits& limits = *request.elbow_limits;
    if (!(limits.min_angle_rad >= 0.0 && limits.min_angle_rad <= kPi)) {
      return Error("elbow_limits.min_angle", "must be in [0, pi]",
                   FormatValue(limits.min_angle_rad));
    }
    if (!(limits.max_angle_rad >= 0.0 && limits.max_angle_rad <= kPi)) {
      return Error("elbow_limits.max_angle", "must be in [0, pi]",
                   FormatValue(limits.max_angle_rad));
    }
    if (!(limits.min_angle_rad <= limits.max_angle_rad)) {
      return Error("elbow_limits.min_angle",
                   "must be <= elbow_limits.max_angle",
                   FormatValue(limits.min_angle_rad) + " > " +
                       FormatValue(limits.max_angle_rad));
    }
    if (request.soften > 0.0) {
      return Error("elbow_limits", "cannot be combined with soften",
                   "soften " + FormatValue(request.soften));
    }
  }
  if (request.end_rotation) {
    const Quat& q = *request.end_rotation;
    const bool finite = std::isfinite(q.x) && std::isfinite(q.y) &&
                        std::isfinite(q.z) && std::isfinite(q.w);
    const std::string value = "(" + FormatValue(q.x) + ", " + FormatValue(q.y) +
                              ", " + FormatValue(q.z) + ", " +
                              FormatValue(q.w) + ")";
    if (!finite || (q.x == 0.0 && q.y == 0.0 && q.z == 0.0 && q.w == 0.0)) {
      return Error("end_rotation", "must be finite and non-zero", value);
    }
    if (!IsSimilarity(LinearPart(request.end_joint), /*proper=*/false)) {
      return Error("end_rotation",
                   "needs end_joint to be a rotation times a non-zero uniform "
                   "scale (to 1e-6 relative)",
                   "end_joint " + FormatFrame(request.end_joint));
    }
  }
  if (auto e =
          CheckUnitRange("end_rotation_weight", request.end_rotation_weight)) {
    return e;
  }
  return std::nullopt;
}

JointsSolution SolveTwoBoneJoints(const JointsRequest& request) {
  const Chain c = ToRootCoordinates(request);
  const Hinge hinge = HingeOf(c);
  const double upper = Norm(c.elbow);
  const double lower = Norm(Sub(c.end, c.elbow));
  const double tolerance =
      EffectiveTolerance(Limb2{{0.0, 0.0}, upper, lower}, request.tolerance);
  const double distance = Norm(c.target);
  JointsSolution solution;

  // The outcome table on the hinge's own range, and the distance root -> end
  // of the pose it gives.
  double aim = distance;
  if (distance > tolerance && request.soften > 0.0) {
    aim = SoftenedDistance(request.soften, distance, hinge.d_max);
    solution.soften_distance = distance - aim;
  }
  double reach;
  if (distance <= tolerance) {
    solution.outcome = Outcome::kTargetAtRoot;
    reach = hinge.d_min;
  } else if (aim > hinge.d_max + tolerance) {
    solution.outcome = Outcome::kTooFar;
    reach = hinge.d_max;
  } else if (aim < hinge.d_min - tolerance) {
    solution.outcome = Outcome::kTooClose;
    reach = hinge.d_min;
  } else if (std::abs(aim - hinge.d_max) <= tolerance ||
             std::abs(aim - hinge.d_min) <= tolerance) {
    solution.outcome = Outcome::kReachedSingular;
    reach = std::abs(aim - hinge.d_max) <= std::abs(aim - hinge.d_min)
                ? hinge.d_max
                : hinge.d_min;
  } else {
    solution.outcome = Outcome::kReached;
    reach = aim;
  }

  // Limits: the bend range as a range of distances (the bend fixes the
  // distance whatever the axis), met with the hinge's own.
  if (request.elbow_limits) {
    const double hi_limit =
        DistanceAtBend(upper, lower, request.elbow_limits->min_angle_rad);
    const double lo_limit =
        DistanceAtBend(upper, lower, request.elbow_limits->max_angle_rad);
    double lo = std::max(hinge.d_min, lo_limit);
    double hi = std::min(hinge.d_max, hi_limit);
    if (lo > hi) {  // no reachable bend within the limits: the nearest one
      lo = hi = lo_limit > hinge.d_max ? hinge.d_max : hinge.d_min;
    }
    const double limited = std::clamp(reach, lo, hi);
    if (std::abs(limited - reach) > tolerance) {
      solution.outcome = Outcome::kLimited;
    }
    reach = limited;
  }

  // The elbow's turn: the hinge angle of the pose, on the opening branch
  // (exactly 0 and -pi at the boundaries, where acos would be noise).
  double angle_rad;
  if (reach >= hinge.d_max) {
    angle_rad = 0.0;
  } else if (reach <= hinge.d_min) {
    angle_rad = -kPi;
  } else {
    angle_rad = AngleForDistance(hinge, reach);
  }
  double turn_rad = Wrap(angle_rad - hinge.input_angle_rad);
  if (reach > hinge.d_min && reach < hinge.d_max) {
    turn_rad = RefineTurn(c, turn_rad, reach, upper + lower);
  }
  const Quat elbow_turn = Canonical(FromAxisAngle(c.axis_in_elbow, turn_rad));

  // The root's turn. (u0, w0): the end's direction and the elbow's side after
  // the elbow's turn; (u1, w1) where they go.
  const Vec3 end_turned = EndAfterElbowTurn(c, elbow_turn);
  const Vec3 upper_direction = Unit(c.elbow);
  Quat root_turn;
  if (distance <= tolerance) {
    // A half turn, if needed, about the hinge axis's part normal to the
    // upper bone: the bend keeps its sense.
    const Vec3 normal =
        Cross(upper_direction, Unit(Cross(c.axis, upper_direction)));
    root_turn = MaxAbs(c.pole) > 0.0
                    ? FromVectors(upper_direction, Unit(c.pole), normal)
                    : Quat{};
    root_turn = Canonical(root_turn);
  } else {
    const Vec3 u0 =
        MaxAbs(end_turned) > 0.0 ? Unit(end_turned) : upper_direction;
    Vec3 w0;
    if (!internal::PerpendicularUnit(upper_direction, u0, kPoleLineThreshold,
                                     &w0)) {
      w0 = Unit(Cross(c.axis, u0));  // straight or folded: the bend side
    }
    const Vec3 u1 = Unit(c.target);
    Vec3 w1;
    const bool pole_defines_plane =
        MaxAbs(c.pole) > 0.0 &&
        internal::PerpendicularUnit(Unit(c.pole), u1, kPoleLineThreshold, &w1);
    // Without a pole plane a half turn, if needed, is about the bend plane's
    // normal, so the bend keeps its sense about the hinge.
    root_turn = pole_defines_plane ? FromFrames(u0, w0, u1, w1)
                                   : FromVectors(u0, u1, Cross(u0, w0));
    root_turn = Canonical(
        Multiply(FromAxisAngle(u1, request.twist_angle_rad), root_turn));
  }

  // Weight, then the corrected frames the way a skeleton composes them.
  solution.root_correction = NlerpFromIdentity(root_turn, request.weight);
  solution.elbow_correction = NlerpFromIdentity(elbow_turn, request.weight);
  const Frame3& root = request.root_joint;
  const Mat3 root_linear =
      Multiply(c.root_linear, ToMatrix(solution.root_correction));
  const auto root_to_model = [&](Vec3 p) {
    return Add(root.origin, Apply(root_linear, p));
  };
  const Mat3 elbow_linear =
      Multiply(root_linear,
               Multiply(c.elbow_linear, ToMatrix(solution.elbow_correction)));
  const Vec3 elbow_origin = root_to_model(c.elbow);
  const Mat3 end_local =
      Multiply(c.elbow_inverse, LinearPart(request.end_joint));
  Mat3 end_linear = Multiply(elbow_linear, end_local);
  const Vec3 end_origin =
      Add(elbow_origin, Apply(elbow_linear, c.end_in_elbow));

  if (request.end_rotation) {
    const Quat current = FromMatrix(RotationFactor(end_linear));
    const Quat goal = Canonical(*request.end_rotation);
    solution.end_correction =
        SlerpFromIdentity(Multiply(Conjugate(current), goal),
                          request.weight * request.end_rotation_weight);
    end_linear = Multiply(end_linear, ToMatrix(solution.end_correction));
  }

  solution.root_joint = {root_linear.c0, root_linear.c1, root_linear.c2,
                         root.origin};
  solution.elbow_joint = {elbow_linear.c0, elbow_linear.c1, elbow_linear.c2,
                          elbow_origin};
  solution.end_joint = {end_linear.c0, end_linear.c1, end_linear.c2,
                        end_origin};
  solution.elbow = elbow_origin;
  solution.end = end_origin;
  solution.miss_distance = Norm(Sub(end_origin, request.target));
  const Vec3 lower_weighted =
      Sub(EndAfterElbowTurn(c, solution.elbow_correction), c.elbow);
  // atan2 of |p x q| and p . q does not need a unit q, only one scaled away
  // from underflow: a subnormal lower bone is a valid chain, whose Unit()
  // would be 0 / 0.
  const Vec3 p = upper_direction;
  Vec3 q = lower_weighted;
  if (const double largest = MaxAbs(q); largest > 0.0) {
    q = {q.x / largest, q.y / largest, q.z / largest};
  }
  solution.elbow_angle_rad = std::atan2(Norm(Cross(p, q)), Dot(p, q));
  return solution;
}

}  // namespace ik
