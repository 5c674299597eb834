// Cost of verifying one answer (random cases over every region of the
// annulus, analytic claims precomputed), per engine. A benchmark, not a test:
//   build/verify_suite/verify_benchmark --benchmark_min_time=2
// 100,000 cases take (time per case) x 1e5; see also
//   build/verify_suite/ik-verify --in-process --no-catalogue --random 100000
#include <vector>

#include "benchmark/benchmark.h"
#include "verify/logging.h"
#include "verify/verifier.h"
#include "verify_suite/in_process_source.h"
#include "verify_suite/random_cases.h"

namespace ik::verify {
namespace {

struct Workload {
  std::vector<NamedCase> cases;
  std::vector<Claim> claims;
};

const Workload& Random() {
  static const Workload* workload = [] {
    auto* w = new Workload;
    w->cases = RandomCases(100'000, 1);
    for (const NamedCase& c : w->cases) w->claims.push_back(AnalyticClaim(c.c));
    return w;
  }();
  return *workload;
}

void BM_Verify(benchmark::State& state) {
  InitLogging("verify_benchmark");
  const Workload& w = Random();
  VerifierOptions options;
  options.minimize.engine =
      state.range(0) == 0 ? Engine::kTinySolver : Engine::kCeresSolver;
  std::size_t i = 0;
  std::size_t failed = 0;
  for (auto _ : state) {
    const Report r = Verify(options, w.cases[i].c, w.claims[i]);
    failed += r.passed() ? 0 : 1;
    benchmark::DoNotOptimize(r);
    i = (i + 1) % w.cases.size();
  }
  state.counters["failed"] = static_cast<double>(failed);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Verify)->Arg(0)->Arg(1)->ArgName("ceres_solve");

void BM_Analytic(benchmark::State& state) {
  const Workload& w = Random();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(AnalyticClaim(w.cases[i].c));
    i = (i + 1) % w.cases.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Analytic);

}  // namespace
}  // namespace ik::verify

BENCHMARK_MAIN();
