// Vector arithmetic of the spatial solvers (internal, not installed): the
// scaled norm and unit vector that neither overflow nor underflow for
// components within kMaxMagnitude, and the Gram-Schmidt perpendicular.
#ifndef IK_SOLVER_VEC3_MATH_H_
#define IK_SOLVER_VEC3_MATH_H_

#include <algorithm>
#include <cmath>

#include "ik/two_bone_3d.h"

namespace ik::internal {

inline Vec3 Add(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 Sub(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 Scale(Vec3 a, double k) { return {a.x * k, a.y * k, a.z * k}; }
inline double Dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 Cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

inline double MaxAbs(Vec3 v) {
  return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

// |v| without overflow or underflow: the components are divided by the
// largest one first (inputs bounded by kMaxMagnitude give differences below
// 4e300, whose squares would overflow; subnormal ones would underflow).
inline double Norm(Vec3 v) {
  const double m = MaxAbs(v);
  if (m == 0.0) return 0.0;
  const Vec3 q{v.x / m, v.y / m, v.z / m};
  return m * std::sqrt(Dot(q, q));
}

// v / |v| for v != 0, computed in the same scaled form as Norm.
inline Vec3 Unit(Vec3 v) {
  const double m = MaxAbs(v);
  const Vec3 q{v.x / m, v.y / m, v.z / m};
  return Scale(q, 1.0 / std::sqrt(Dot(q, q)));
}

// The unit component of `direction` (unit) perpendicular to `u` (unit), or
// false when its length (the sine of the angle between them) is at most
// `threshold`. Gram-Schmidt twice, so the result is orthogonal to u to
// rounding even when the first pass cancels most digits.
inline bool PerpendicularUnit(Vec3 direction, Vec3 u, double threshold,
                              Vec3* w) {
  const Vec3 first = Sub(direction, Scale(u, Dot(direction, u)));
  if (!(Norm(first) > threshold)) return false;
  const Vec3 second = Sub(first, Scale(u, Dot(first, u)));
  *w = Unit(second);
  return true;
}

// The distance root -> end of bones `upper` and `lower` at interior bend
// `bend_rad` (0 straight, pi folded), whatever the hinge: the law of cosines
// as the length of upper + lower turned by the bend, which neither
// overflows nor loses the folded end's digits.
inline double DistanceAtBend(double upper, double lower, double bend_rad) {
  return std::hypot(upper + lower * std::cos(bend_rad),
                    lower * std::sin(bend_rad));
}

}  // namespace ik::internal

#endif  // IK_SOLVER_VEC3_MATH_H_
