#include "ik/reach_shaping.h"

#include <cmath>
#include <limits>
#include <vector>

#include "gtest/gtest.h"

namespace ik {
namespace {

// SoftenedDistance's closed form, written out independently of expm1.
double Curve(double soften, double d, double s) {
  const double da = soften * s, ds = s - da;
  return d <= ds ? d : ds + da * (1.0 - std::exp(-(d - ds) / da));
}

struct CurveCase {
  double soften;
  double distance;
  double total_length;
};

class SoftenedDistanceTest : public testing::TestWithParam<CurveCase> {};

TEST_P(SoftenedDistanceTest, MatchesTheCurveAndStaysBelowDistanceAndLength) {
  const CurveCase c = GetParam();
  const double value = SoftenedDistance(c.soften, c.distance, c.total_length);
  EXPECT_NEAR(value, Curve(c.soften, c.distance, c.total_length),
              1e-14 * c.total_length);
  EXPECT_LE(value, c.distance);
  EXPECT_LE(value, c.total_length);
  EXPECT_GE(value, 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SoftenedDistanceTest,
    testing::Values(CurveCase{0.1, 0.0, 2.0}, CurveCase{0.1, 1.0, 2.0},
                    CurveCase{0.1, 1.8, 2.0}, CurveCase{0.1, 1.80001, 2.0},
                    CurveCase{0.1, 1.9, 2.0}, CurveCase{0.1, 2.0, 2.0},
                    CurveCase{0.1, 3.0, 2.0}, CurveCase{0.1, 1e6, 2.0},
                    CurveCase{0.5, 1.5, 2.0}, CurveCase{1.0, 0.0, 2.0},
                    CurveCase{1.0, 0.5, 2.0}, CurveCase{1.0, 2.0, 2.0},
                    CurveCase{1.0, 100.0, 2.0}, CurveCase{0.25, 3e-300, 4e-300},
                    CurveCase{0.25, 1e300, 1e300}));

TEST(SoftenedDistanceTest, KnownValues) {
  // s = 2, soften 0.1: da = 0.2, ds = 1.8; at d = s the curve is
  // ds + da (1 - 1/e).
  EXPECT_NEAR(SoftenedDistance(0.1, 2.0, 2.0),
              1.8 + 0.2 * (1.0 - std::exp(-1.0)), 1e-15);
  // soften 1: ds = 0, so the curve is s (1 - exp(-d / s)) from the root on.
  EXPECT_NEAR(SoftenedDistance(1.0, 2.0, 2.0), 2.0 * (1.0 - std::exp(-1.0)),
              1e-15);
  // Far beyond reach it approaches s from below (equal once rounded).
  EXPECT_LE(SoftenedDistance(0.1, 1e9, 2.0), 2.0);
  EXPECT_LT(SoftenedDistance(0.1, 2.5, 2.0), 2.0);
  EXPECT_NEAR(SoftenedDistance(0.1, 1e9, 2.0), 2.0, 1e-15);
}

TEST(SoftenedDistanceTest, IdentityUpToTheSoftStart) {
  for (double d : {0.0, 0.3, 1.0, 1.5, 1.8}) {
    EXPECT_EQ(SoftenedDistance(0.1, d, 2.0), d) << d;
  }
}

TEST(SoftenedDistanceTest, SoftenZeroIsTheIdentity) {
  for (double d : {0.0, 1e-300, 0.5, 1.999, 2.0, 2.001, 1e10, 1e300}) {
    EXPECT_EQ(SoftenedDistance(0.0, d, 2.0), d) << d;
  }
}

TEST(SoftenedDistanceTest, ContinuousWithSlopeOneAtTheSoftStart) {
  const double s = 2.0, soften = 0.2, ds = s - soften * s;
  for (double h : {1e-4, 1e-6, 1e-8}) {
    const double below = SoftenedDistance(soften, ds - h, s);
    const double above = SoftenedDistance(soften, ds + h, s);
    EXPECT_NEAR(above - below, 2.0 * h, 2.0 * h * h / (soften * s) + 1e-15)
        << h;
    EXPECT_NEAR((above - SoftenedDistance(soften, ds, s)) / h, 1.0,
                h / (soften * s) + 1e-7)
        << h;
  }
}

TEST(SoftenedDistanceTest, MonotonicAndBelowTheTotalLength) {
  const double s = 3.0;
  for (double soften : {0.01, 0.1, 0.5, 1.0}) {
    double previous = -1.0;
    for (int i = 0; i <= 4000; ++i) {
      const double d = i * 0.002;
      const double value = SoftenedDistance(soften, d, s);
      EXPECT_GE(value, previous) << soften << " " << d;
      EXPECT_LE(value, std::min(d, s)) << soften << " " << d;
      if (d > s * (1.0 - soften) + 1e-6) {
        EXPECT_LT(value, d) << soften << " " << d;
      }
      previous = value;
    }
  }
}

TEST(StretchFactorTest, Cases) {
  const StretchOptions on{.enabled = true, .max_ratio = 1.5};
  const double s = 2.0, tol = 1e-9;
  // Off, or within reach: 1.
  EXPECT_EQ(StretchFactor({}, 10.0, s, tol), 1.0);
  EXPECT_EQ(StretchFactor({.enabled = false, .max_ratio = 3.0}, 2.5, s, tol),
            1.0);
  EXPECT_EQ(StretchFactor(on, 1.0, s, tol), 1.0);
  EXPECT_EQ(StretchFactor(on, s, s, tol), 1.0);
  EXPECT_EQ(StretchFactor(on, s + tol, s, tol), 1.0);
  // Beyond reach, below max_ratio: d / s.
  EXPECT_EQ(StretchFactor(on, 2.5, s, tol), 1.25);
  // At exactly max_ratio and beyond it: max_ratio.
  EXPECT_EQ(StretchFactor(on, 3.0, s, tol), 1.5);
  EXPECT_EQ(StretchFactor(on, 30.0, s, tol), 1.5);
  // max_ratio 1 never stretches.
  EXPECT_EQ(StretchFactor({.enabled = true, .max_ratio = 1.0}, 3.0, s, tol),
            1.0);
}

}  // namespace
}  // namespace ik
