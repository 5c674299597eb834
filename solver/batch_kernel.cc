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
#include <cstddef>
#include <limits>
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

// Targets per pass of the kernel: the loops below share scratch arrays this
// long, which stay in L1 (9 arrays x 8 bytes x 256 = 18 KiB; the 5 spare
// outputs are touched only when one output of a wanted part is not asked).
constexpr std::size_t kChunk = 256;

// The outcome table for an unscaled distance; first matching row wins.
// Bitwise & and | (not && and ||) keep the masks branch-free; the outcome
// masks (at_root, too_far, too_close, singular, else reached) are exclusive.
// Filled through a reference: returned by value, GCC 12 keeps the struct in
// memory and the loop that uses it no longer vectorises.
struct Classified {
  bool at_root, too_far, too_close, singular;
  bool stretched;  // too far, or singular nearer the stretched boundary
  bool folded;     // too close, or singular nearer the folded boundary
  bool reached;    // none of the above
};
[[gnu::always_inline]] inline void Classify(double distance, double tolerance,
                                            double sum, double difference,
                                            Classified& k) {
  const bool at_root = distance <= tolerance;
  // Gaps against the tolerance, exactly as SolveTwoBone classifies.
  const bool too_far = (distance - sum > tolerance) & !at_root;
  const bool too_close =
      (difference - distance > tolerance) & !at_root & !too_far;
  const double stretch_gap = std::abs(distance - sum);
  const double fold_gap = std::abs(distance - difference);
  const double nearest_gap = stretch_gap < fold_gap ? stretch_gap : fold_gap;
  const bool singular =
      (nearest_gap <= tolerance) & !at_root & !too_far & !too_close;
  const bool singular_stretched = singular & (stretch_gap <= fold_gap);
  k.at_root = at_root;
  k.too_far = too_far;
  k.too_close = too_close;
  k.singular = singular;
  k.stretched = too_far | singular_stretched;
  k.folded = too_close | (singular & !singular_stretched);
  k.reached = !(at_root | too_far | too_close | singular);
}

// The kernel, inlined into one function per instruction set. GCC 12 will not
// if-convert a loop that also calls functions, so each chunk runs as three
// loops: (1) geometry and outcome table, branch-free selects, no calls,
// ending in the arguments of the two atan2 calls; (2) the two libmvec atan2
// calls, nothing else; (3) the angles, outcome and end position as
// branch-free selects, no calls. Every outcome's pose is formed and the
// outcome selects among them; lanes of other outcomes may compute NaN or inf,
// which the selects discard.
//
// Two atan2 per target: the shoulder's is the reached pose's upper-bone
// direction, or for every other outcome the target direction (stretched and
// folded poses lie on the target ray), selected before the call; the elbow's
// is the reached interior angle.
//
// End positions are the closed form of each pose, not forward kinematics of
// its angles (which would cost four vector cos per target, more than half
// the kernel): the reached end is the target itself; a stretched end lies at
// s along the target ray, a folded one at f; the target-at-root end at
// upper - lower along the reference direction. Each equals the forward
// kinematics of the returned angles to rounding (~1e-16 of the limb's size,
// tested against SolveTwoBone to 1e-12).
//
// kAngles and kEnds say which of the two independent parts of the answer are
// wanted (the outcome always is): without angles there is no Heron and no
// atan2, without ends no end position or miss distance. A null output of a
// wanted part is written to scratch instead.
template <bool kAngles, bool kEnds>
[[gnu::always_inline]] inline void Kernel(
    const BatchConstants& c, std::size_t count,
    const double* __restrict target_x, const double* __restrict target_y,
    Outcome* __restrict outcome, double* __restrict shoulder_out,
    double* __restrict elbow_out, double* __restrict miss_out,
    double* __restrict end_x_out, double* __restrict end_y_out) {
  // The constants as locals: loads through `c` could alias the stores and
  // would stay in the loops.
  const double root_x = c.root_x, root_y = c.root_y;
  const double scale_a = c.scale_a, scale_b = c.scale_b;
  const double scaled_sum = c.sum, scaled_difference = c.difference;
  const double sq_difference = c.sq_difference;
  const double tolerance = c.unscaled_tolerance, sum = c.unscaled_sum,
               difference = c.unscaled_difference, sign = c.sign;
  const double at_root_dx = c.at_root_end_dx, at_root_dy = c.at_root_end_dy;
  const double folded_elbow = sign * kPi;
  const double wrapped_reference = Wrap(c.reference_rad);
  // The longer bone points along the target ray in a folded pose.
  const double folded_offset = c.upper_is_longer ? 0.0 : kPi;
  alignas(64) double d[kChunk], unit_x[kChunk], unit_y[kChunk],
      shoulder_y[kChunk], shoulder_x[kChunk], elbow_y[kChunk], elbow_x[kChunk],
      shoulder_raw[kChunk], elbow_mag[kChunk];
  // Where a null output of a wanted part goes (one array per output, so the
  // __restrict pointers below never share storage).
  alignas(64) double spare_shoulder[kChunk], spare_elbow[kChunk],
      spare_end_x[kChunk], spare_end_y[kChunk], spare_miss[kChunk];
  for (std::size_t begin = 0; begin < count; begin += kChunk) {
    const std::size_t n = std::min(kChunk, count - begin);
    const double* __restrict tx = target_x + begin;
    const double* __restrict ty = target_y + begin;

    // (1) The distance exactly as SolveTwoBone computes it, the ratio-form
    // Heron of its reached pose, and the atan2 arguments.
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = tx[i] - root_x;
      const double dy = ty[i] - root_y;
      const double distance = RobustDistance(dx, dy);
      d[i] = distance;
      if constexpr (!kAngles && !kEnds) continue;
      // As SolveTwoBone: a distance that underflows when scaled stays > 0.
      const double scaled = distance * scale_a * scale_b;
      const double di = scaled > kSmallestNormal ? scaled : kSmallestNormal;
      // Division and square root are the kernel's bottleneck (not atan2), so
      // each is taken once: SolveTwoBone's three square roots of the
      // ratio-form Heron become one of their product, which in a reached
      // lane (f < d < s) is below 32 (no overflow) and, in ratio form, does
      // not underflow; other lanes are discarded. Rounding differs from
      // SolveTwoBone by an ulp or two.
      const double inverse_di = 1.0 / di;
      const double across =
          0.5 * __builtin_sqrt((scaled_sum - di) * (scaled_sum + di) *
                               ((di - scaled_difference) * inverse_di) *
                               ((di + scaled_difference) * inverse_di));
      const double offset = sq_difference * (0.5 * inverse_di);
      const double along = offset + 0.5 * di;
      const double remaining = 0.5 * di - offset;
      // The unit vector root->target without dividing by the distance,
      // whose inverse overflows when it is subnormal: from RobustDistance's
      // own ratio and root (the compiler shares them), one division by a
      // number in [1, sqrt(2)].
      const double ax = dx < 0 ? -dx : dx, ay = dy < 0 ? -dy : dy;
      const bool x_larger = ax > ay;
      const double larger = x_larger ? ax : ay;
      const double smaller = x_larger ? ay : ax;
      const double ratio = larger > 0.0 ? smaller / larger : 0.0;
      const double inverse_root = 1.0 / __builtin_sqrt(1.0 + ratio * ratio);
      const double cos_t =
          __builtin_copysign(x_larger ? 1.0 : ratio, dx) * inverse_root;
      const double sin_t =
          __builtin_copysign(x_larger ? ratio : 1.0, dy) * inverse_root;
      if constexpr (kEnds) {
        unit_x[i] = cos_t;
        unit_y[i] = sin_t;
      }
      if constexpr (!kAngles) continue;
      const double signed_across = sign * across;
      Classified k;
      Classify(distance, tolerance, sum, difference, k);
      const bool reached = k.reached;
      shoulder_y[i] = reached ? sin_t * along - cos_t * signed_across : dy;
      shoulder_x[i] = reached ? cos_t * along + sin_t * signed_across : dx;
      // Unreached lanes compute NaN here (the square root of a negative);
      // libmvec's atan2 sends a vector with a NaN lane to its scalar
      // fallback, so those lanes get (0, 1) instead (their elbow is
      // selected from the outcome below).
      elbow_y[i] = reached ? across * di : 0.0;
      elbow_x[i] = reached ? along * remaining - across * across : 1.0;
    }

    // (2) The vector atan2 calls.
    if constexpr (kAngles) {
      for (std::size_t i = 0; i < n; ++i) {
        shoulder_raw[i] = atan2(shoulder_y[i], shoulder_x[i]);
        elbow_mag[i] = atan2(elbow_y[i], elbow_x[i]);
      }
    }

    // (3) Angles, outcome and end position of the selected pose.
    const auto at = [begin](double* out, double* spare) {
      return out != nullptr ? out + begin : spare;
    };
    double* __restrict shoulder = at(shoulder_out, spare_shoulder);
    double* __restrict elbow = at(elbow_out, spare_elbow);
    Outcome* __restrict kinds = outcome + begin;
    double* __restrict end_x_at = at(end_x_out, spare_end_x);
    double* __restrict end_y_at = at(end_y_out, spare_end_y);
    double* __restrict miss = at(miss_out, spare_miss);
    for (std::size_t i = 0; i < n; ++i) {
      const double di = d[i];
      Classified k;
      Classify(di, tolerance, sum, difference, k);

      if constexpr (kAngles) {
        double s = Wrap(shoulder_raw[i] + (k.folded ? folded_offset : 0.0));
        s = k.at_root ? wrapped_reference : s;
        double e = sign * elbow_mag[i];
        e = (k.folded | k.at_root) ? folded_elbow : e;
        e = k.stretched ? 0.0 : e;
        shoulder[i] = s;
        elbow[i] = e;
      }
      // A chain of int selects here defeats GCC 12's if-conversion; with
      // exclusive masks, a sum of offsets from kReached is the same value.
      constexpr int kBase = static_cast<int>(Outcome::kReached);
      const int kind =
          kBase +
          int(k.singular) *
              (static_cast<int>(Outcome::kReachedSingular) - kBase) +
          int(k.too_close) * (static_cast<int>(Outcome::kTooClose) - kBase) +
          int(k.too_far) * (static_cast<int>(Outcome::kTooFar) - kBase) +
          int(k.at_root) * (static_cast<int>(Outcome::kTargetAtRoot) - kBase);
      kinds[i] = static_cast<Outcome>(kind);

      if constexpr (kEnds) {
        // The end: the target when reached, else on the target ray
        // (stretched: at s, folded: at f) or along the reference direction
        // (at the root).
        const double reach = k.stretched ? sum : difference;
        double end_dx = reach * unit_x[i], end_dy = reach * unit_y[i];
        end_dx = k.at_root ? at_root_dx : end_dx;
        end_dy = k.at_root ? at_root_dy : end_dy;
        const double end_x = k.reached ? tx[i] : root_x + end_dx;
        const double end_y = k.reached ? ty[i] : root_y + end_dy;
        end_x_at[i] = end_x;
        end_y_at[i] = end_y;
        miss[i] = RobustDistance(end_x - tx[i], end_y - ty[i]);
      }
    }
  }
}

#define IK_KERNEL_ARGS                                                      \
  const BatchConstants &c, std::size_t n, const double *x, const double *y, \
      Outcome *o, double *s, double *e, double *m, double *ex, double *ey

// One kernel per instruction set; the wanted parts are chosen here, once per
// call, so each of the four variants is its own branch-free loop.
#define IK_KERNEL_BODY                                              \
  const bool angles = s != nullptr || e != nullptr;                 \
  const bool ends = m != nullptr || ex != nullptr || ey != nullptr; \
  if (angles && ends) {                                             \
    Kernel<true, true>(c, n, x, y, o, s, e, m, ex, ey);             \
  } else if (angles) {                                              \
    Kernel<true, false>(c, n, x, y, o, s, e, m, ex, ey);            \
  } else if (ends) {                                                \
    Kernel<false, true>(c, n, x, y, o, s, e, m, ex, ey);            \
  } else {                                                          \
    Kernel<false, false>(c, n, x, y, o, s, e, m, ex, ey);           \
  }

void KernelSse2(IK_KERNEL_ARGS) { IK_KERNEL_BODY }

[[gnu::target("avx2,fma")]] void KernelAvx2(IK_KERNEL_ARGS) { IK_KERNEL_BODY }

[[gnu::target("avx512f,avx512dq,avx512vl")]] void KernelAvx512(IK_KERNEL_ARGS) {
  IK_KERNEL_BODY
}

#undef IK_KERNEL_BODY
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
  // An empty span's data() may be null or not: make "not wanted" null.
  const auto wanted = [](std::span<double> values) {
    return values.empty() ? nullptr : values.data();
  };
  run(c, target_x.size(), target_x.data(), target_y.data(),
      output.outcome.data(), wanted(output.shoulder_angle_rad),
      wanted(output.elbow_angle_rad), wanted(output.miss_distance),
      wanted(output.end_x), wanted(output.end_y));
}

}  // namespace ik::internal
