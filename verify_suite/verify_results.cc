// Verifies a run's answers on a pool of threads.
#include "verify_suite/verify_results.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include "verify/joints_verifier.h"
#include "verify/verifier.h"
#include "verify/verifier_3d.h"
#include "verify_suite/agreement.h"

namespace ik::verify {

void VerifyResults(const SuiteOptions& options,
                   std::vector<CaseResult>& results,
                   const ProgressFn& progress) {
  const auto verify_one = [&options](CaseResult& result) {
    const PathResult* reference = nullptr;
    for (PathResult& p : result.paths) {
      if (!p.answered) continue;
      p.report = result.case_joints
                     ? VerifyJoints(options.verifier, *result.case_joints,
                                    p.claim_joints)
                 : result.case_3d
                     ? Verify3(options.verifier, *result.case_3d, p.claim_3d)
                     : Verify(options.verifier, result.named.c, p.claim);
      if (reference == nullptr) {
        reference = &p;
        continue;
      }
      std::string d =
          result.case_joints
              ? DisagreementJoints(*result.case_joints, options.verifier,
                                   *reference, p)
          : result.case_3d
              ? Disagreement3(*result.case_3d, options.verifier, *reference, p)
              : Disagreement(result.named.c, options.verifier, *reference, p);
      if (!d.empty()) result.disagreements.push_back(std::move(d));
    }
  };
  // Blocks small enough to balance the costlier cases (limits, 3D) across
  // threads, large enough that the shared counter is not contended.
  constexpr std::size_t kBlock = 64;
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  const auto work = [&] {
    for (std::size_t begin = next.fetch_add(kBlock); begin < results.size();
         begin = next.fetch_add(kBlock)) {
      const std::size_t end = std::min(results.size(), begin + kBlock);
      for (std::size_t i = begin; i < end; ++i) verify_one(results[i]);
      const std::size_t before = done.fetch_add(end - begin);
      if (progress && before / kProgressEveryCases !=
                          (before + end - begin) / kProgressEveryCases) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress("verified", before + end - begin, results.size());
      }
    }
  };
  const int threads =
      options.threads > 0
          ? options.threads
          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(work);
  work();
  for (std::thread& t : workers) t.join();
  if (progress) progress("verified", results.size(), results.size());
}

}  // namespace ik::verify
