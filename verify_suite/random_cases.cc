// Seeded random planar, reach-shaping and 3D cases.
#include "verify_suite/random_cases.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "verify/geometry.h"
#include "verify/text.h"

namespace ik::verify {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Deterministic on every platform, unlike the std:: distributions.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // [0, 1)
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Below(int n) {
    return static_cast<int>(Next() % static_cast<std::uint64_t>(n));
  }

 private:
  std::uint64_t state_;
};

struct RandomLimb {
  Limb limb;
  double tolerances[2];
};

RandomLimb MakeRandomLimb(SplitMix64& rng, int index) {
  RandomLimb r;
  const double upper = std::pow(10.0, rng.Uniform(-3.0, 3.0));
  // One limb in four has equal bones, one in four very unequal ones.
  double ratio = std::pow(10.0, rng.Uniform(-1.0, 1.0));
  if (index % 4 == 1) ratio = 1.0;
  if (index % 4 == 3)
    ratio = std::pow(10.0, rng.Uniform(2.0, 4.0)) * (rng.Below(2) ? 1.0 : -1.0);
  if (ratio < 0) ratio = -1.0 / ratio;
  r.limb.upper_length = upper;
  r.limb.lower_length = upper * ratio;
  const double s = r.limb.upper_length + r.limb.lower_length;
  if (index % 2 == 0) {
    r.limb.root = {rng.Uniform(-100.0, 100.0) * s,
                   rng.Uniform(-100.0, 100.0) * s};
  }
  r.tolerances[0] = 0.0;
  r.tolerances[1] = std::pow(10.0, rng.Uniform(-12.0, -4.0)) * s;
  return r;
}

}  // namespace

std::vector<NamedCase> RandomReachShapingCases(std::size_t count,
                                               std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<NamedCase> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    Case c;
    const double upper = std::pow(10.0, rng.Uniform(-1.0, 1.0));
    c.limb = {{rng.Uniform(-10, 10), rng.Uniform(-10, 10)},
              upper,
              upper * std::pow(10.0, rng.Uniform(-0.5, 0.5))};
    c.bend = rng.Below(2) ? Bend::kNegative : Bend::kPositive;
    const double s = c.limb.upper_length + c.limb.lower_length;
    const double angle = rng.Uniform(-kPi, kPi);
    const double d = s * rng.Uniform(0.0, 1.6);
    c.target = {c.limb.root.x + d * std::cos(angle),
                c.limb.root.y + d * std::sin(angle)};
    const char* kind = "";
    switch (rng.Below(3)) {
      case 0: {
        kind = "limits";
        const double s0 = rng.Uniform(-kPi, kPi), s1 = rng.Uniform(-kPi, kPi);
        const double e0 = rng.Uniform(-kPi, kPi), e1 = rng.Uniform(-kPi, kPi);
        c.limits = JointLimits{std::min(s0, s1), std::max(s0, s1),
                               std::min(e0, e1), std::max(e0, e1)};
        break;
      }
      case 1:
        kind = "stretch";
        c.stretch = {true, rng.Uniform(1.0, 1.5)};
        break;
      default:
        kind = "soften";
        c.soften = rng.Uniform(0.0, 1.0);
        break;
    }
    out.push_back({text::Cat("random_", kind, "_", i), c});
  }
  return out;
}

std::vector<NamedCase3> RandomCases3(std::size_t count, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<NamedCase3> out;
  out.reserve(count);
  const auto direction = [&rng] {
    // Uniform on the sphere.
    const double z = rng.Uniform(-1.0, 1.0);
    const double a = rng.Uniform(-kPi, kPi);
    const double r = std::sqrt(1.0 - z * z);
    return Vec3{r * std::cos(a), r * std::sin(a), z};
  };
  for (std::size_t i = 0; i < count; ++i) {
    Case3 c;
    const double upper = std::pow(10.0, rng.Uniform(-1.0, 1.0));
    c.limb = {
        {rng.Uniform(-10, 10), rng.Uniform(-10, 10), rng.Uniform(-10, 10)},
        upper,
        upper * std::pow(10.0, rng.Uniform(-0.5, 0.5))};
    const double s = c.limb.upper_length + c.limb.lower_length;
    const Vec3 t = direction();
    const double d = s * rng.Uniform(0.0, 1.6);
    c.target = {c.limb.root.x + d * t.x, c.limb.root.y + d * t.y,
                c.limb.root.z + d * t.z};
    const Vec3 p = direction();
    const double pd = s * rng.Uniform(0.1, 3.0);
    c.pole = {c.limb.root.x + pd * p.x, c.limb.root.y + pd * p.y,
              c.limb.root.z + pd * p.z};
    switch (rng.Below(3)) {
      case 0:
        c.stretch = {true, rng.Uniform(1.0, 1.5)};
        break;
      case 1:
        c.soften = rng.Uniform(0.0, 1.0);
        break;
      default:
        break;
    }
    out.push_back({text::Cat("random3_", i), c});
  }
  return out;
}

std::vector<NamedCase> RandomCases(std::size_t count, std::uint64_t seed) {
  SplitMix64 rng(seed);
  constexpr int kLimbs = 8;
  std::vector<RandomLimb> limbs;
  for (int i = 0; i < kLimbs; ++i) limbs.push_back(MakeRandomLimb(rng, i));
  std::vector<NamedCase> out;
  out.reserve(count);
  for (std::size_t n = 0; n < count; ++n) {
    const RandomLimb& r = limbs[rng.Below(kLimbs)];
    Case c;
    c.limb = r.limb;
    c.bend = rng.Below(2) ? Bend::kNegative : Bend::kPositive;
    c.tolerance = r.tolerances[rng.Below(2)];
    if (rng.Below(5) == 0) {
      const double a = rng.Uniform(-kPi, kPi);
      c.reference_direction = {std::cos(a), std::sin(a)};
    }
    const double s = c.limb.upper_length + c.limb.lower_length;
    const double f = std::abs(c.limb.upper_length - c.limb.lower_length);
    const double tol = EffectiveTolerance(c);
    double d = 0.0;
    const char* kind = "";
    const int bucket = rng.Below(100);
    if (bucket < 30) {
      kind = "inside";
      d = rng.Uniform(f, s);
    } else if (bucket < 45) {
      kind = "beyond";
      d = s * (1.0 + std::pow(10.0, rng.Uniform(-8.0, 3.0)));
    } else if (bucket < 55) {
      kind = "hole";
      d = rng.Uniform(0.0, f);
    } else if (bucket < 70) {
      kind = "outer_boundary";
      d = s + tol * rng.Uniform(-3.0, 3.0);
    } else if (bucket < 85) {
      kind = "inner_boundary";
      d = std::abs(f + tol * rng.Uniform(-3.0, 3.0));
    } else if (bucket < 90) {
      kind = "root";
      d = tol * rng.Uniform(0.0, 3.0);
    } else {
      // Exactly one tolerance from a boundary, or one ulp past that.
      kind = "exact_boundary";
      const double edges[] = {s + tol, s - tol, f + tol, f - tol, tol};
      d = std::abs(edges[rng.Below(5)]);
      const int step = rng.Below(3);
      if (step == 1) d = std::nextafter(d, kInfinity);
      if (step == 2) d = std::nextafter(d, -kInfinity);
    }
    // Exact boundary cases run along an axis, where the realised distance is
    // d itself when the root is at the origin.
    const double angle = std::string_view(kind) == "exact_boundary"
                             ? rng.Below(4) * (kPi / 2)
                             : rng.Uniform(-kPi, kPi);
    const double ca = std::abs(std::cos(angle)) < 1e-15 ? 0.0 : std::cos(angle);
    const double sa = std::abs(std::sin(angle)) < 1e-15 ? 0.0 : std::sin(angle);
    c.target = {c.limb.root.x + d * ca, c.limb.root.y + d * sa};
    out.push_back({text::Cat("random_", seed, "_", n, "_", kind), c});
  }
  return out;
}

}  // namespace ik::verify
