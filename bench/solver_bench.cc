// Solver benchmarks: the scalar analytic solve, the batch kernel on each
// instruction set, and Orocos KDL's numerical LMA solver on the same planar
// chain (when KDL is installed), each with its accuracy as a counter: the
// worst distance from a reachable target to the forward kinematics of the
// returned angles (not the reported end, which for the analytic solver is the
// target itself).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "benchmark/benchmark.h"
#include "ik/forward_kinematics.h"
#include "ik/two_bone_solver.h"
#include "solver/batch_kernel.h"

#ifdef IK_HAVE_KDL
#include "kdl/chain.hpp"
#include "kdl/chainfksolverpos_recursive.hpp"
#include "kdl/chainiksolverpos_lma.hpp"
#endif

namespace ik {
namespace {

// The classic tutorial limb; targets spread over the reachable annulus and a
// little beyond it, fixed by the seed so every run solves the same set.
const Limb2 kLimb{{0, 0}, 104, 185};

struct Targets {
  std::vector<double> x, y;
};

Targets MakeTargets(std::size_t n, bool reachable_only) {
  Targets t;
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  const double inner = 81 * (reachable_only ? 1.01 : 0.5);
  const double outer = 289 * (reachable_only ? 0.99 : 1.2);
  std::uniform_real_distribution<double> radius(inner, outer);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = angle(rng), r = radius(rng);
    t.x.push_back(r * std::cos(a));
    t.y.push_back(r * std::sin(a));
  }
  return t;
}

void BM_SolveScalar(benchmark::State& state) {
  const Targets t = MakeTargets(1024, false);
  std::size_t i = 0;
  for (auto _ : state) {
    const Solution2 s = SolveTwoBone(kLimb, {t.x[i], t.y[i]}, {});
    benchmark::DoNotOptimize(s);
    i = (i + 1) & 1023;
  }
  double worst_reached_miss = 0;
  for (std::size_t k = 0; k < t.x.size(); ++k) {
    const Solution2 s = SolveTwoBone(kLimb, {t.x[k], t.y[k]}, {});
    if (!IsReached(s.outcome)) continue;
    const Pose2 pose = ForwardKinematics(kLimb, s.pose.shoulder_angle_rad,
                                         s.pose.elbow_angle_rad);
    worst_reached_miss =
        std::max(worst_reached_miss,
                 std::hypot(pose.end.x - t.x[k], pose.end.y - t.y[k]));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["worst_miss"] = worst_reached_miss;
}
BENCHMARK(BM_SolveScalar);

// The peer of BM_SolveScalar: the textbook single-pose solve, clamped
// law-of-cosines acos for the elbow, the shoulder as the target's direction
// minus the angle the lower bone makes, then forward kinematics for the end
// (the textbook has no closed-form end). One pose, no classification, no
// scaling, no tolerance; the same limb and the same targets.
struct PlainPose {
  double shoulder_angle_rad, elbow_angle_rad, end_x, end_y;
};
PlainPose PlainLawOfCosines(const Limb2& limb, double target_x,
                            double target_y) {
  const double u = limb.upper_length, l = limb.lower_length;
  const double dx = target_x - limb.root.x, dy = target_y - limb.root.y;
  const double cos_elbow = std::clamp(
      (dx * dx + dy * dy - u * u - l * l) / (2.0 * u * l), -1.0, 1.0);
  PlainPose p;
  p.elbow_angle_rad = std::acos(cos_elbow);
  p.shoulder_angle_rad =
      std::atan2(dy, dx) -
      std::atan2(l * std::sin(p.elbow_angle_rad), u + l * cos_elbow);
  const double forearm_rad = p.shoulder_angle_rad + p.elbow_angle_rad;
  p.end_x = limb.root.x + u * std::cos(p.shoulder_angle_rad) +
            l * std::cos(forearm_rad);
  p.end_y = limb.root.y + u * std::sin(p.shoulder_angle_rad) +
            l * std::sin(forearm_rad);
  return p;
}

void BM_PlainLawOfCosines(benchmark::State& state) {
  const Targets t = MakeTargets(1024, false);
  std::size_t i = 0;
  for (auto _ : state) {
    const PlainPose p = PlainLawOfCosines(kLimb, t.x[i], t.y[i]);
    benchmark::DoNotOptimize(p);
    i = (i + 1) & 1023;
  }
  double worst_reached_miss = 0;
  for (std::size_t k = 0; k < t.x.size(); ++k) {
    if (!IsReached(SolveTwoBone(kLimb, {t.x[k], t.y[k]}, {}).outcome)) continue;
    const PlainPose p = PlainLawOfCosines(kLimb, t.x[k], t.y[k]);
    worst_reached_miss = std::max(
        worst_reached_miss, std::hypot(p.end_x - t.x[k], p.end_y - t.y[k]));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["worst_miss"] = worst_reached_miss;
}
BENCHMARK(BM_PlainLawOfCosines);

// The batch kernel over 10,000 targets with instruction set range(0): the
// full answer, or (angles_only) the outcome and angles only, with empty end
// and miss spans as SolveBatch asks with answer_fields ANGLES, so the end
// positions and miss distances are not computed.
void RunBatchKernel(benchmark::State& state, bool angles_only) {
  const auto isa = static_cast<internal::Isa>(state.range(0));
  if (!internal::IsaSupported(isa)) {
    state.SkipWithError("instruction set not supported on this CPU");
    return;
  }
  state.SetLabel(std::string(internal::IsaName(isa)));
  const std::size_t n = static_cast<std::size_t>(state.range(1));
  const Targets t = MakeTargets(n, false);
  std::vector<Outcome> outcome(n);
  std::vector<double> shoulder(n), elbow(n), miss(n), end_x(n), end_y(n);
  const BatchOutput output =
      angles_only ? BatchOutput{outcome, shoulder, elbow}
                  : BatchOutput{outcome, shoulder, elbow, miss, end_x, end_y};
  double worst_reached_miss = 0;
  for (auto _ : state) {
    internal::SolveBatchKernel(isa, kLimb, t.x, t.y, {}, output);
    benchmark::ClobberMemory();
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (IsReached(outcome[i])) {
      const Pose2 pose = ForwardKinematics(kLimb, shoulder[i], elbow[i]);
      worst_reached_miss =
          std::max(worst_reached_miss,
                   std::hypot(pose.end.x - t.x[i], pose.end.y - t.y[i]));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(n));
  state.counters["worst_miss"] = worst_reached_miss;
}

void BM_BatchKernel(benchmark::State& state) { RunBatchKernel(state, false); }
void BM_BatchKernelAnglesOnly(benchmark::State& state) {
  RunBatchKernel(state, true);
}
const std::vector<std::int64_t> kKernelIsas = {
    static_cast<int>(internal::Isa::kSse2),
    static_cast<int>(internal::Isa::kAvx2),
    static_cast<int>(internal::Isa::kAvx512)};
BENCHMARK(BM_BatchKernel)->ArgsProduct({kKernelIsas, {10000}});
BENCHMARK(BM_BatchKernelAnglesOnly)->ArgsProduct({kKernelIsas, {10000}});

#ifdef IK_HAVE_KDL
// The same limb as a KDL chain: two revolute joints about z, links along x.
KDL::Chain PlanarChain() {
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                KDL::Frame(KDL::Vector(104, 0, 0))));
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                KDL::Frame(KDL::Vector(185, 0, 0))));
  return chain;
}

void BM_KdlLma(benchmark::State& state) {
  const KDL::Chain chain = PlanarChain();
  // Position only: weights 1 on x, y; 0 on z and the rotations, which a
  // planar two-joint chain cannot control.
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1, 1, 0, 0, 0, 0;
  KDL::ChainIkSolverPos_LMA solver(chain, weights);
  KDL::ChainFkSolverPos_recursive fk(chain);
  const Targets t = MakeTargets(1024, true);
  KDL::JntArray q_init(2), q_out(2);
  q_init(0) = 0.1;
  q_init(1) = 0.5;
  std::size_t i = 0;
  double worst_miss = 0;
  int failures = 0;
  for (auto _ : state) {
    const KDL::Frame goal(KDL::Vector(t.x[i], t.y[i], 0));
    const int rc = solver.CartToJnt(q_init, goal, q_out);
    failures += rc < 0;
    KDL::Frame reached;
    fk.JntToCart(q_out, reached);
    worst_miss = std::max(worst_miss, (reached.p - goal.p).Norm());
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["worst_miss"] = worst_miss;
  state.counters["failures"] = failures;
}
BENCHMARK(BM_KdlLma);
#endif

}  // namespace
}  // namespace ik

BENCHMARK_MAIN();
