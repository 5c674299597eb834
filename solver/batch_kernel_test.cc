#include "solver/batch_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "gtest/gtest.h"

namespace ik::internal {
namespace {

// Agreement required between the batch and scalar paths, relative
// to the limb's size (|root| + upper + lower) for positions and miss, and to
// pi for angles.
constexpr double kRelativeAgreement = 1e-12;

struct Batch {
  Limb2 limb;
  SolveOptions options;
  std::vector<double> x, y;
};

// Targets over every outcome, including exact boundaries, for limbs from
// 1e-9 to 1e9 with roots far from the origin.
std::vector<Batch> Batches() {
  std::vector<Batch> batches;
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (double scale : {1e-300, 1e-9, 1e-3, 1.0, 104.0, 1e6, 1e9, 1e290}) {
    for (const auto& [upper, lower] :
         {std::pair{1.0, 1.0}, {104.0 / 185, 1.0}, {1.0, 0.3}, {1.0, 1e-6}}) {
      for (Bend bend : {Bend::kPositive, Bend::kNegative}) {
        Batch b;
        b.limb = {{scale * 37.5, -scale * 12.25}, upper * scale, lower * scale};
        b.options.bend = bend;
        const double s = b.limb.upper_length + b.limb.lower_length;
        const double f = std::abs(b.limb.upper_length - b.limb.lower_length);
        const double tol = EffectiveTolerance(b.limb, 0.0);
        for (int i = 0; i < 1003; ++i) {
          const double a = 2 * M_PI * unit(rng) - M_PI;
          double d = 1.3 * s * unit(rng);
          switch (i % 10) {  // boundaries, exactly and within tolerance
            case 0:
              d = s;
              break;
            case 1:
              d = f;
              break;
            case 2:
              d = s + tol * (2 * unit(rng) - 1);
              break;
            case 3:
              d = f + tol * (2 * unit(rng) - 1);
              break;
            case 4:
              d = tol * unit(rng);
              break;
            case 5:
              d = s + 3 * tol;
              break;
            case 6:
              d = s + tol;
              break;  // boundaries exactly on the tolerance
            case 7:
              d = f - tol;
              break;
            case 8:
              d = std::nextafter(s + tol, 0.0);
              break;
            default:
              break;
          }
          b.x.push_back(b.limb.root.x + d * std::cos(a));
          b.y.push_back(b.limb.root.y + d * std::sin(a));
        }
        b.x.push_back(b.limb.root.x);  // exactly at the root
        b.y.push_back(b.limb.root.y);
        batches.push_back(std::move(b));
      }
    }
  }
  return batches;
}

class BatchKernelTest : public testing::TestWithParam<Isa> {};

TEST_P(BatchKernelTest, AgreesWithScalarSolve) {
  const Isa isa = GetParam();
  if (!IsaSupported(isa)) GTEST_SKIP() << IsaName(isa) << " not on this CPU";
  std::size_t compared = 0;
  for (const Batch& b : Batches()) {
    const std::size_t n = b.x.size();
    std::vector<Outcome> outcome(n);
    std::vector<double> shoulder(n), elbow(n), miss(n), end_x(n), end_y(n);
    SolveBatchKernel(isa, b.limb, b.x, b.y, b.options,
                     {outcome, shoulder, elbow, miss, end_x, end_y});
    const double size = std::hypot(b.limb.root.x, b.limb.root.y) +
                        b.limb.upper_length + b.limb.lower_length;
    for (std::size_t i = 0; i < n; ++i) {
      const Solution2 s = SolveTwoBone(b.limb, {b.x[i], b.y[i]}, b.options);
      ASSERT_EQ(OutcomeName(outcome[i]), OutcomeName(s.outcome)) << i;
      // Angles compared on the circle: pi and -pi are the same direction.
      const double shoulder_gap =
          std::remainder(shoulder[i] - s.pose.shoulder_angle_rad, 2 * M_PI);
      ASSERT_LE(std::abs(shoulder_gap), kRelativeAgreement * M_PI) << i;
      ASSERT_GT(shoulder[i], -M_PI);
      ASSERT_LE(shoulder[i], M_PI);
      ASSERT_LE(std::abs(elbow[i] - s.pose.elbow_angle_rad),
                kRelativeAgreement * M_PI)
          << i;
      ASSERT_LE(std::abs(end_x[i] - s.pose.end.x), kRelativeAgreement * size);
      ASSERT_LE(std::abs(end_y[i] - s.pose.end.y), kRelativeAgreement * size);
      ASSERT_LE(std::abs(miss[i] - s.miss_distance), kRelativeAgreement * size);
      ASSERT_TRUE(std::isfinite(miss[i]));
      ++compared;
    }
  }
  EXPECT_GT(compared, 40000u);
}

// Asking for part of the answer (BatchOutput's empty spans) skips the rest
// and changes none of the bits of what is asked: every subset of the six
// outputs equals the full answer, and an unasked output is not written.
TEST_P(BatchKernelTest, PartialOutputsEqualTheFullAnswer) {
  const Isa isa = GetParam();
  if (!IsaSupported(isa)) GTEST_SKIP() << IsaName(isa) << " not on this CPU";
  constexpr int kOutputs = 6;  // shoulder, elbow, miss, end_x, end_y, outcome
  const std::vector<Batch> batches = Batches();
  for (std::size_t b_index = 0; b_index < batches.size(); b_index += 7) {
    const Batch& b = batches[b_index];
    const std::size_t n = b.x.size();
    std::vector<Outcome> full_outcome(n);
    std::vector<std::vector<double>> full(kOutputs - 1, std::vector<double>(n));
    SolveBatchKernel(
        isa, b.limb, b.x, b.y, b.options,
        {full_outcome, full[0], full[1], full[2], full[3], full[4]});
    for (int mask = 0; mask < (1 << (kOutputs - 1)); ++mask) {
      std::vector<Outcome> outcome(n);
      std::vector<std::vector<double>> part(kOutputs - 1);
      std::span<double> spans[kOutputs - 1];
      for (int k = 0; k < kOutputs - 1; ++k) {
        if ((mask >> k) & 1) {
          part[k].assign(n, 0.0);
          spans[k] = part[k];
        }
      }
      SolveBatchKernel(
          isa, b.limb, b.x, b.y, b.options,
          {outcome, spans[0], spans[1], spans[2], spans[3], spans[4]});
      ASSERT_EQ(outcome, full_outcome) << "mask " << mask;
      for (int k = 0; k < kOutputs - 1; ++k) {
        if (!((mask >> k) & 1)) continue;
        for (std::size_t i = 0; i < n; ++i) {
          // Bit-identical, NaN-free: == on the values, not a tolerance.
          ASSERT_EQ(part[k][i], full[k][i])
              << "mask " << mask << " output " << k << " target " << i;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isas, BatchKernelTest,
                         testing::Values(Isa::kSse2, Isa::kAvx2, Isa::kAvx512),
                         [](const testing::TestParamInfo<Isa>& param_info) {
                           return std::string(IsaName(param_info.param));
                         });

TEST(BatchKernelTest, BestIsaIsSupported) {
  EXPECT_TRUE(IsaSupported(BestIsa()));
  EXPECT_TRUE(IsaSupported(Isa::kSse2));
}

TEST(BatchKernelTest, SubnormalLimbStaysFinite) {
  const double tiny = std::numeric_limits<double>::denorm_min();
  const std::vector<double> x = {0, tiny, 1}, y = {0, 0, 1};
  std::vector<Outcome> outcome(3);
  std::vector<double> shoulder(3), elbow(3), miss(3), end_x(3), end_y(3);
  for (Isa isa : {Isa::kSse2, Isa::kAvx2, Isa::kAvx512}) {
    if (!IsaSupported(isa)) continue;
    SolveBatchKernel(isa, {{0, 0}, tiny, tiny}, x, y, {},
                     {outcome, shoulder, elbow, miss, end_x, end_y});
    EXPECT_EQ(outcome[0], Outcome::kTargetAtRoot) << IsaName(isa);
    EXPECT_EQ(outcome[2], Outcome::kTooFar) << IsaName(isa);
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(std::isfinite(shoulder[i]) && std::isfinite(elbow[i]) &&
                  std::isfinite(miss[i]) && std::isfinite(end_x[i]) &&
                  std::isfinite(end_y[i]))
          << IsaName(isa) << " " << i;
    }
  }
}

// An empty batch touches no output: spans of length 0 into sentinel-filled
// buffers leave every sentinel in place, with every instruction set.
TEST(BatchKernelTest, EmptyBatchWritesNothing) {
  constexpr int kBuffer = 16;  // wider than any vector
  constexpr double kSentinel = -12345.0;
  for (Isa isa : {Isa::kSse2, Isa::kAvx2, Isa::kAvx512}) {
    if (!IsaSupported(isa)) continue;
    const std::vector<double> x(kBuffer, 0.5), y(kBuffer, 0.5);
    std::vector<Outcome> outcome(kBuffer, Outcome::kLimited);
    std::vector<double> shoulder(kBuffer, kSentinel), elbow(kBuffer, kSentinel),
        miss(kBuffer, kSentinel), end_x(kBuffer, kSentinel),
        end_y(kBuffer, kSentinel);
    SolveBatchKernel(isa, {{0, 0}, 1, 1}, std::span(x).first(0),
                     std::span(y).first(0), {},
                     {std::span(outcome).first(0), std::span(shoulder).first(0),
                      std::span(elbow).first(0), std::span(miss).first(0),
                      std::span(end_x).first(0), std::span(end_y).first(0)});
    EXPECT_EQ(std::count(outcome.begin(), outcome.end(), Outcome::kLimited),
              kBuffer)
        << IsaName(isa);
    for (const std::vector<double>* written :
         {&shoulder, &elbow, &miss, &end_x, &end_y}) {
      EXPECT_EQ(std::count(written->begin(), written->end(), kSentinel),
                kBuffer)
          << IsaName(isa);
    }
  }
}

}  // namespace
}  // namespace ik::internal
