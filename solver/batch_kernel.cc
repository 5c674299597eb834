// Branch-free, vectorisable two-bone batch solve, built three times (SSE2,
// AVX2, AVX-512) and dispatched on the CPU's features.
//
// Compiled with -O3 -fno-math-errno -fno-trapping-math -ffp-contract=off (see
// CMakeLists.txt): the first lets sqrt become one instruction, the second
// lets GCC if-convert the outcome selects, the third keeps the AVX2/AVX-512
// builds from fusing a*b+c into FMA, which rounds differently from the
// scalar solver and would classify a target on a tolerance boundary
// differently. None changes any result; no -ffast-math, so IEEE rounding,
// signed zeros and infinities are preserved.
#include "solver/batch_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstddef>
#include <numbers>

// libmvec (glibc >= 2.35) has a vector variant of atan2; declaring it simd
// lets GCC call _ZGV{b,d,e}N2vv_atan2 from a vectorised loop. glibc only
// declares it itself under -ffast-math.
extern "C" {
double atan2(double, double) noexcept __attribute__((simd("notinbranch")));
}

namespace ik::internal {
namespace {

constexpr double kSmallestNormal = std::numeric_limits<double>::min();

constexpr double kPi = std::numbers::pi;

// Everything about the limb and options that is the same for every target,
// in the scaled units of SolveTwoBone (longer bone in [1, 2)).
struct BatchConstants {
  double root_x, root_y;
  double upper_length, lower_length;  // unscaled, for forward kinematics
  double scale_a, scale_b;  // 2^-k as two factors that cannot overflow
  double upper, lower, sum, difference;
  double sq_difference;  // upper^2 - lower^2, factored
  // The outcome table, unscaled as in SolveTwoBone (no overflow possible).
  double unscaled_sum, unscaled_difference, unscaled_tolerance;
  double sign;           // +1 or -1: the bend
  double reference_rad;  // shoulder angle when the target is at the root
  // The end of the target-at-root pose (upper bone along the reference
  // direction, folded), relative to the root.
  double at_root_end_dx, at_root_end_dy;
  bool upper_is_longer;
};

BatchConstants Prepare(const Limb2& limb, const SolveOptions& options) {
  BatchConstants c;
  c.root_x = limb.root.x;
  c.root_y = limb.root.y;
  c.upper_length = limb.upper_length;
  c.lower_length = limb.lower_length;
  const int exponent =
      std::ilogb(std::max(limb.upper_length, limb.lower_length));
  c.scale_a = std::ldexp(1.0, -(exponent / 2));
  c.scale_b = std::ldexp(1.0, -(exponent - exponent / 2));
  c.upper = std::ldexp(limb.upper_length, -exponent);
  c.lower = std::ldexp(limb.lower_length, -exponent);
  c.sum = c.upper + c.lower;
  c.difference = std::abs(c.upper - c.lower);
  c.sq_difference = (c.upper - c.lower) * (c.upper + c.lower);
  c.unscaled_sum = limb.upper_length + limb.lower_length;
  c.unscaled_difference = std::abs(limb.upper_length - limb.lower_length);
  c.unscaled_tolerance = EffectiveTolerance(limb, options.tolerance);
  c.sign = options.bend == Bend::kNegative ? -1.0 : 1.0;
  const Vec2 ref = options.reference_direction;
  c.reference_rad =
      (ref.x == 0.0 && ref.y == 0.0) ? 0.0 : std::atan2(ref.y, ref.x);
  c.upper_is_longer = limb.upper_length >= limb.lower_length;
  const double reach_when_folded = limb.upper_length - limb.lower_length;
  c.at_root_end_dx = reach_when_folded * std::cos(c.reference_rad);
  c.at_root_end_dy = reach_when_folded * std::sin(c.reference_rad);
  return c;
}

// Wraps an angle in [-3pi, 3pi) into (-pi, pi], exactly as SolveTwoBone does;
// written as two selects so the loop stays free of control flow.
inline double Wrap(double angle_rad) {
  double wrapped = angle_rad > kPi ? angle_rad - 2.0 * kPi : angle_rad;
  wrapped = wrapped <= -kPi ? wrapped + 2.0 * kPi : wrapped;
  return wrapped;
}

// Targets per pass of the kernel: the three loops below share scratch arrays
// this long, which stay in L1 (9 arrays x 8 bytes x 256 = 18 KiB).
constexpr std::size_t kChunk = 256;

// The kernel, inlined into one function per instruction set. GCC 12 will not
// if-convert a loop that also calls functions, so each chunk runs as separate
// loops: (0) the distance; (1) the libmvec calls of the geometry, no selects;
// (2) the outcome table, the angles and the end position as branch-free
// selects, no calls. Every outcome's pose is formed and the outcome selects
// among them; lanes of other outcomes may compute NaN or inf, which the
// selects discard.
//
// End positions are the closed form of each pose, not forward kinematics of
// its angles (which would cost four vector cos per target, more than half
// the kernel): the reached end is the target itself; a stretched end lies at
// s along the target ray, a folded one at f; the target-at-root end at
// upper - lower along the reference direction. Each equals the forward
// kinematics of the returned angles to rounding (~1e-16 of the limb's size,
// tested against SolveTwoBone to 1e-12).
[[gnu::always_inline]] inline void Kernel(
    const BatchConstants& c, std::size_t count,
    const double* __restrict target_x, const double* __restrict target_y,
    Outcome* __restrict outcome, double* __restrict shoulder_out,
    double* __restrict elbow_out, double* __restrict miss_out,
    double* __restrict end_x_out, double* __restrict end_y_out) {
  const double folded_elbow = c.sign * kPi;
  const double wrapped_reference = Wrap(c.reference_rad);
  // The longer bone points along the target ray in a folded pose.
  const double folded_offset = c.upper_is_longer ? 0.0 : kPi;
  alignas(64) double d[kChunk], theta[kChunk], reached_shoulder_raw[kChunk],
      reached_elbow_mag[kChunk];
  for (std::size_t begin = 0; begin < count; begin += kChunk) {
    const std::size_t n = std::min(kChunk, count - begin);
    const double* __restrict tx = target_x + begin;
    const double* __restrict ty = target_y + begin;
    double* __restrict shoulder = shoulder_out + begin;
    double* __restrict elbow = elbow_out + begin;

    // (0) The distance, exactly as SolveTwoBone computes it (selects, no
    // calls, so this loop vectorises on its own).
    for (std::size_t i = 0; i < n; ++i) {
      d[i] = RobustDistance(tx[i] - c.root_x, ty[i] - c.root_y);
    }

    // (1) Geometry: the ratio-form Heron and the two atan2s of SolveTwoBone.
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = tx[i] - c.root_x;
      const double dy = ty[i] - c.root_y;
      const double distance = d[i];
      // As SolveTwoBone: a distance that underflows when scaled stays > 0.
      const double di =
          std::max(distance * c.scale_a * c.scale_b, kSmallestNormal);
      const double across = 0.5 * std::sqrt((c.sum - di) * (c.sum + di)) *
                            std::sqrt((di - c.difference) / di) *
                            std::sqrt((di + c.difference) / di);
      const double offset = c.sq_difference / (2.0 * di);
      const double along = offset + 0.5 * di;
      const double remaining = 0.5 * di - offset;
      const double cos_t = dx / distance, sin_t = dy / distance;
      const double signed_across = c.sign * across;
      theta[i] = atan2(dy, dx);
      reached_shoulder_raw[i] = atan2(sin_t * along - cos_t * signed_across,
                                      cos_t * along + sin_t * signed_across);
      reached_elbow_mag[i] =
          atan2(across * di, along * remaining - across * across);
    }

    // (2) The outcome table; first matching row wins. Bitwise & and | (not
    // && and ||) keep the masks branch-free; the masks are exclusive. The
    // constants are copied to locals: loads through `c` could alias the
    // stores and would stay in the loop.
    const double tolerance = c.unscaled_tolerance, sum = c.unscaled_sum,
                 difference = c.unscaled_difference, sign = c.sign;
    const double root_x = c.root_x, root_y = c.root_y;
    const double at_root_dx = c.at_root_end_dx, at_root_dy = c.at_root_end_dy;
    Outcome* __restrict kinds = outcome + begin;
    for (std::size_t i = 0; i < n; ++i) {
      const double di = d[i];
      const bool at_root = di <= tolerance;
      // Gaps against the tolerance, exactly as SolveTwoBone classifies.
      const bool too_far = (di - sum > tolerance) & !at_root;
      const bool too_close =
          (difference - di > tolerance) & !at_root & !too_far;
      const double stretch_gap = std::abs(di - sum);
      const double fold_gap = std::abs(di - difference);
      const double nearest_gap =
          stretch_gap < fold_gap ? stretch_gap : fold_gap;
      const bool singular =
          (nearest_gap <= tolerance) & !at_root & !too_far & !too_close;
      const bool singular_stretched = singular & (stretch_gap <= fold_gap);
      const bool stretched = too_far | singular_stretched;
      const bool folded = too_close | (singular & !singular_stretched);

      const double reached_elbow = sign * reached_elbow_mag[i];
      const double reached_shoulder = Wrap(reached_shoulder_raw[i]);
      const double stretched_shoulder = Wrap(theta[i]);
      const double folded_shoulder = Wrap(theta[i] + folded_offset);

      double s = reached_shoulder;
      s = folded ? folded_shoulder : s;
      s = stretched ? stretched_shoulder : s;
      s = at_root ? wrapped_reference : s;
      double e = reached_elbow;
      e = (folded | at_root) ? folded_elbow : e;
      e = stretched ? 0.0 : e;
      // A chain of int selects here defeats GCC 12's if-conversion; with
      // exclusive masks, a sum of offsets from kReached is the same value.
      constexpr int kBase = static_cast<int>(Outcome::kReached);
      const int kind =
          kBase +
          int(singular) *
              (static_cast<int>(Outcome::kReachedSingular) - kBase) +
          int(too_close) * (static_cast<int>(Outcome::kTooClose) - kBase) +
          int(too_far) * (static_cast<int>(Outcome::kTooFar) - kBase) +
          int(at_root) * (static_cast<int>(Outcome::kTargetAtRoot) - kBase);
      shoulder[i] = s;
      elbow[i] = e;
      kinds[i] = static_cast<Outcome>(kind);

      // The end: the target when reached, else on the target ray (stretched:
      // at s, folded: at f) or along the reference direction (at the root).
      // At the root unit_x/unit_y are NaN (0/0); the select discards them.
      const double dx = tx[i] - root_x, dy = ty[i] - root_y;
      const double unit_x = dx / di, unit_y = dy / di;
      double reach = stretched ? sum : difference;
      double end_dx = reach * unit_x, end_dy = reach * unit_y;
      end_dx = at_root ? at_root_dx : end_dx;
      end_dy = at_root ? at_root_dy : end_dy;
      const bool unreached = stretched | folded | at_root;
      const double end_x = unreached ? root_x + end_dx : tx[i];
      const double end_y = unreached ? root_y + end_dy : ty[i];
      end_x_out[begin + i] = end_x;
      end_y_out[begin + i] = end_y;
      miss_out[begin + i] = RobustDistance(end_x - tx[i], end_y - ty[i]);
    }
  }
}

#define IK_KERNEL_ARGS                                                      \
  const BatchConstants &c, std::size_t n, const double *x, const double *y, \
      Outcome *o, double *s, double *e, double *m, double *ex, double *ey

void KernelSse2(IK_KERNEL_ARGS) { Kernel(c, n, x, y, o, s, e, m, ex, ey); }

[[gnu::target("avx2,fma")]] void KernelAvx2(IK_KERNEL_ARGS) {
  Kernel(c, n, x, y, o, s, e, m, ex, ey);
}

[[gnu::target("avx512f,avx512dq,avx512vl")]] void KernelAvx512(IK_KERNEL_ARGS) {
  Kernel(c, n, x, y, o, s, e, m, ex, ey);
}

#undef IK_KERNEL_ARGS

}  // namespace

std::string_view IsaName(Isa isa) {
  switch (isa) {
    case Isa::kSse2:
      return "sse2";
    case Isa::kAvx2:
      return "avx2";
    case Isa::kAvx512:
      return "avx512";
  }
  return "unknown";
}

bool IsaSupported(Isa isa) {
  switch (isa) {
    case Isa::kSse2:
      return true;
    case Isa::kAvx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::kAvx512:
      return __builtin_cpu_supports("avx512f") &&
             __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl");
  }
  return false;
}

Isa BestIsa() {
  static const Isa best = IsaSupported(Isa::kAvx512) ? Isa::kAvx512
                          : IsaSupported(Isa::kAvx2) ? Isa::kAvx2
                                                     : Isa::kSse2;
  return best;
}

void SolveBatchKernel(Isa isa, const Limb2& limb,
                      std::span<const double> target_x,
                      std::span<const double> target_y,
                      const SolveOptions& options, const BatchOutput& output) {
  const BatchConstants c = Prepare(limb, options);
  const auto run = isa == Isa::kAvx512 ? KernelAvx512
                   : isa == Isa::kAvx2 ? KernelAvx2
                                       : KernelSse2;
  run(c, target_x.size(), target_x.data(), target_y.data(),
      output.outcome.data(), output.shoulder_angle_rad.data(),
      output.elbow_angle_rad.data(), output.miss_distance.data(),
      output.end_x.data(), output.end_y.data());
}

}  // namespace ik::internal
