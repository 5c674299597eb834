// The verification loop of ik-verify: every answered path of every case
// through the verifier, on several threads, then the agreement checks.
#ifndef IK_VERIFY_SUITE_VERIFY_RESULTS_H_
#define IK_VERIFY_SUITE_VERIFY_RESULTS_H_

#include <vector>

#include "verify/verifier_options.h"
#include "verify_suite/answer_source.h"
#include "verify_suite/case_result.h"

namespace ik::verify {

struct SuiteOptions {
  // Also sets how closely paths must agree: equal outcomes and bend signs,
  // claimed ends and misses within its rounding allowance.
  VerifierOptions verifier;
  // Threads that verify cases; 0 = one per hardware thread. Results do not
  // depend on it (each case is verified on its own).
  int threads = 0;
};

// Verifies every answered path of every result and checks agreement.
// Cases are handed out in small blocks to `options.threads` threads;
// `progress` is called from one of them at a time.
void VerifyResults(const SuiteOptions& options,
                   std::vector<CaseResult>& results,
                   const ProgressFn& progress);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_VERIFY_RESULTS_H_
