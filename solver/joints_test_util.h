// Test support for the joint-frame solver's tests (not installed): a small
// affine-matrix helper, independent of the solver's own arithmetic, that
// applies corrections the way a skeleton composes joints (model = parent
// model * local, local' = local * R(q)), and quaternion comparisons.
#ifndef IK_SOLVER_JOINTS_TEST_UTIL_H_
#define IK_SOLVER_JOINTS_TEST_UTIL_H_

#include <algorithm>
#include <cmath>

#include "gtest/gtest.h"
#include "ik/two_bone_joints.h"

namespace ik::joints_test {

// A 3x4 affine matrix, row-major: m[r][0..2] linear, m[r][3] translation.
struct Affine {
  double m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
};

inline Affine FromFrame(const Frame3& f) {
  const Vec3 c[4] = {f.x_axis, f.y_axis, f.z_axis, f.origin};
  Affine a;
  for (int j = 0; j < 4; ++j) {
    a.m[0][j] = c[j].x;
    a.m[1][j] = c[j].y;
    a.m[2][j] = c[j].z;
  }
  return a;
}

inline Frame3 ToFrame(const Affine& a) {
  const auto col = [&](int j) { return Vec3{a.m[0][j], a.m[1][j], a.m[2][j]}; };
  return {col(0), col(1), col(2), col(3)};
}

// a * b as 4x4 matrices with the last row (0, 0, 0, 1).
inline Affine operator*(const Affine& a, const Affine& b) {
  Affine r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = j == 3 ? a.m[i][3] : 0.0;
      for (int k = 0; k < 3; ++k) s += a.m[i][k] * b.m[k][j];
      r.m[i][j] = s;
    }
  }
  return r;
}

// The inverse by cofactors, of the linear part divided by its largest entry
// first so that the determinant cannot overflow.
inline Affine Inverse(const Affine& a) {
  double scale = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) scale = std::max(scale, std::abs(a.m[i][j]));
  }
  double m[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[i][j] = a.m[i][j] / scale;
  }
  const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  const double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  const double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  const double det = (m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02) * scale;
  Affine r;
  r.m[0][0] = c00 / det;
  r.m[1][0] = c01 / det;
  r.m[2][0] = c02 / det;
  r.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
  r.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
  r.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
  r.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
  r.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
  r.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
  for (int i = 0; i < 3; ++i) {
    r.m[i][3] = -(r.m[i][0] * a.m[0][3] + r.m[i][1] * a.m[1][3] +
                  r.m[i][2] * a.m[2][3]);
  }
  return r;
}

inline Vec3 TransformPoint(const Affine& a, Vec3 p) {
  const double v[3] = {p.x, p.y, p.z};
  double r[3];
  for (int i = 0; i < 3; ++i) {
    r[i] = a.m[i][0] * v[0] + a.m[i][1] * v[1] + a.m[i][2] * v[2] + a.m[i][3];
  }
  return {r[0], r[1], r[2]};
}

inline Vec3 TransformVector(const Affine& a, Vec3 p) {
  Affine linear = a;
  for (int i = 0; i < 3; ++i) linear.m[i][3] = 0.0;
  return TransformPoint(linear, p);
}

inline Affine Translation(Vec3 t) {
  Affine a;
  a.m[0][3] = t.x;
  a.m[1][3] = t.y;
  a.m[2][3] = t.z;
  return a;
}

inline Affine Scaling(Vec3 s) {
  Affine a;
  a.m[0][0] = s.x;
  a.m[1][1] = s.y;
  a.m[2][2] = s.z;
  return a;
}

// The rotation of unit quaternion q as the map v -> q v q* (each column the
// image of a basis vector by two quaternion products).
inline Affine Rotation(const Quat& q) {
  const auto mul = [](const Quat& a, const Quat& b) {
    return Quat{a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z,
                a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x,
                a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
  };
  const Quat conj{-q.x, -q.y, -q.z, q.w};
  Affine a;
  const Quat basis[3] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  for (int j = 0; j < 3; ++j) {
    const Quat r = mul(mul(q, basis[j]), conj);
    a.m[0][j] = r.x;
    a.m[1][j] = r.y;
    a.m[2][j] = r.z;
  }
  return a;
}

// Rotation about `axis` (any length) by `angle_rad`, right-handed.
inline Quat AxisAngle(Vec3 axis, double angle_rad) {
  const double n =
      std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
  const double s = std::sin(angle_rad / 2) / n;
  return {axis.x * s, axis.y * s, axis.z * s, std::cos(angle_rad / 2)};
}

inline Affine AxisAngleMatrix(Vec3 axis, double angle_rad) {
  return Rotation(AxisAngle(axis, angle_rad));
}

// The three model frames after applying a solution's corrections as a
// skeleton does: each joint's local transform kept, times its correction.
struct Corrected {
  Affine root, elbow, end;
};

inline Corrected ApplyCorrections(const JointsRequest& r,
                                  const JointsSolution& s) {
  const Affine root = FromFrame(r.root_joint);
  const Affine elbow = FromFrame(r.elbow_joint);
  const Affine end = FromFrame(r.end_joint);
  const Affine elbow_local = Inverse(root) * elbow;
  const Affine end_local = Inverse(elbow) * end;
  Corrected c;
  c.root = root * Rotation(s.root_correction);
  c.elbow = c.root * elbow_local * Rotation(s.elbow_correction);
  c.end = c.elbow * end_local * Rotation(s.end_correction);
  return c;
}

inline Vec3 Origin(const Affine& a) {
  return {a.m[0][3], a.m[1][3], a.m[2][3]};
}

inline double Distance(Vec3 a, Vec3 b) {
  return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z);
}

// Unit, w >= 0: the tests also check the solver's canonical form.
inline void ExpectCanonical(const Quat& q) {
  EXPECT_NEAR(std::hypot(std::hypot(q.x, q.y), std::hypot(q.z, q.w)), 1.0,
              1e-15);
  EXPECT_GE(q.w, 0.0);
  if (q.w == 0.0) {
    const double first = q.x != 0.0 ? q.x : q.y != 0.0 ? q.y : q.z;
    EXPECT_GT(first, 0.0);
  }
}

// q and expected describe the same rotation (q or -q), component-wise
// within `tolerance`.
inline ::testing::AssertionResult SameRotation(const Quat& q,
                                               const Quat& expected,
                                               double tolerance) {
  const double same =
      std::max({std::abs(q.x - expected.x), std::abs(q.y - expected.y),
                std::abs(q.z - expected.z), std::abs(q.w - expected.w)});
  const double opposite =
      std::max({std::abs(q.x + expected.x), std::abs(q.y + expected.y),
                std::abs(q.z + expected.z), std::abs(q.w + expected.w)});
  if (std::min(same, opposite) <= tolerance) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "got (" << q.x << ", " << q.y << ", " << q.z << ", " << q.w
         << "), expected +-(" << expected.x << ", " << expected.y << ", "
         << expected.z << ", " << expected.w << ")";
}

inline double Norm(Vec3 a) { return std::hypot(a.x, a.y, a.z); }

// Validates (expecting success) and solves `r`, and checks what every answer
// must satisfy: finite values; canonical quaternions; the elbow correction a
// turn about elbow_axis only; the returned frames, elbow, end and
// miss_distance equal to composing the corrections as a skeleton does;
// elbow_angle_rad in [0, pi].
inline JointsSolution SolveChecked(const JointsRequest& r) {
  const auto error = ValidateJointsRequest(r);
  EXPECT_FALSE(error.has_value()) << error->message;
  const JointsSolution s = SolveTwoBoneJoints(r);
  for (const Quat& q :
       {s.root_correction, s.elbow_correction, s.end_correction}) {
    for (double v : {q.x, q.y, q.z, q.w}) EXPECT_TRUE(std::isfinite(v));
    ExpectCanonical(q);
  }
  const Vec3 h = r.elbow_axis;
  const Vec3 v{s.elbow_correction.x, s.elbow_correction.y,
               s.elbow_correction.z};
  const Vec3 cross{h.y * v.z - h.z * v.y, h.z * v.x - h.x * v.z,
                   h.x * v.y - h.y * v.x};
  EXPECT_LE(Norm(cross), 1e-15 * Norm(h)) << "not a turn about elbow_axis";
  const Corrected c = ApplyCorrections(r, s);
  const double size = Norm(Origin(c.root)) + Distance(Origin(c.root), s.elbow) +
                      Distance(s.elbow, s.end) + 1.0;
  const Affine frames[3] = {FromFrame(s.root_joint), FromFrame(s.elbow_joint),
                            FromFrame(s.end_joint)};
  const Affine* composed[3] = {&c.root, &c.elbow, &c.end};
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 4; ++j) {
        EXPECT_TRUE(std::isfinite(frames[k].m[i][j]));
        EXPECT_NEAR(frames[k].m[i][j], composed[k]->m[i][j], 1e-12 * size)
            << "frame " << k << " entry " << i << "," << j;
      }
    }
  }
  EXPECT_LE(Distance(Origin(c.elbow), s.elbow), 1e-12 * size);
  EXPECT_LE(Distance(Origin(c.end), s.end), 1e-12 * size);
  EXPECT_NEAR(s.miss_distance, Distance(Origin(c.end), r.target), 1e-12 * size);
  EXPECT_GE(s.elbow_angle_rad, 0.0);
  EXPECT_LE(s.elbow_angle_rad, 3.141592653589793);
  EXPECT_TRUE(std::isfinite(s.soften_distance));
  return s;
}

}  // namespace ik::joints_test

#endif  // IK_SOLVER_JOINTS_TEST_UTIL_H_
