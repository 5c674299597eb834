// The ik-verify suite: collects answers for a list of cases from the analytic
// library in process or from a live server, verifies every answer, and checks
// that the answers of the different paths agree.
//
// Not part of the ik_verify library (which shares no code with the solver):
// the in-process source links ik::solver to produce the answers to check.
#ifndef IK_VERIFY_SUITE_H_
#define IK_VERIFY_SUITE_H_

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "verify/cases.h"
#include "verify/verifier.h"

namespace ik::verify {

// The path an answer came by: the API's three RPCs, or in process the
// library's SolveTwoBone (kSolve) and SolveTwoBoneBatch (kBatch).
enum class Path { kSolve, kBatch, kStream };
std::string_view PathName(Path path);  // "Solve", "SolveBatch", "SolveStream"

struct PathResult {
  Path path = Path::kSolve;
  // False when the path gave no answer: `error` says why (an RPC status).
  bool answered = false;
  std::string error;
  Claim claim;
  Report report;  // valid when answered
};

struct CaseResult {
  NamedCase named;
  std::vector<PathResult> paths;
  // Disagreements between paths ("SolveBatch vs Solve: ...").
  std::vector<std::string> disagreements;

  // Every path answered, every answer passed, all agree.
  bool passed() const;
  // The edge class and expected outcome (from the first answered path).
  EdgeClass edge_class() const;
  // Worst relative position error and miss gap over the paths; summed
  // minimisation time.
  double relative_position_error() const;
  double relative_miss_gap() const;
  double ceres_seconds() const;
};

// Called now and then during long runs with (stage, done, total).
using ProgressFn = std::function<void(std::string_view stage, std::size_t done,
                                      std::size_t total)>;

// Where answers come from.
class AnswerSource {
 public:
  virtual ~AnswerSource() = default;
  // "in-process" or "server 127.0.0.1:50051".
  virtual std::string Describe() const = 0;
  // Appends one PathResult per path to each results[i] (results[i].named is
  // cases[i]); a path that cannot carry a case (SolveBatch with a reference
  // direction other than +x) is left out for it. Fails only when nothing
  // could be asked at all.
  virtual absl::Status Answer(std::vector<CaseResult>& results,
                              const ProgressFn& progress) = 0;
};

// The analytic library, called directly: Solve and SolveBatch paths.
std::unique_ptr<AnswerSource> InProcessSource();
// The analytic library's answer to `c` (SolveTwoBone), as a claim.
Claim AnalyticClaim(const Case& c);

struct ServerOptions {
  std::string address;  // host:port
  // Time to wait for the first connection; UNAVAILABLE after it.
  std::chrono::seconds connect_timeout{5};
  // Deadline of each RPC (of the whole stream for SolveStream).
  std::chrono::seconds rpc_deadline{60};
  // Targets per SolveBatch call (<= the server's --max-batch).
  std::size_t batch_size = 1000;
  // Concurrent unary Solve calls.
  int solve_threads = 4;
};
// A live server over gRPC: Solve, SolveBatch and SolveStream paths.
// UNAVAILABLE when it cannot connect within options.connect_timeout.
absl::StatusOr<std::unique_ptr<AnswerSource>> ConnectToServer(
    const ServerOptions& options);

struct SuiteOptions {
  // Also sets how closely paths must agree: equal outcomes and bend signs,
  // claimed ends and misses within its rounding allowance.
  VerifierOptions verifier;
};

// Verifies every answered path of every result and checks agreement.
void VerifyResults(const SuiteOptions& options,
                   std::vector<CaseResult>& results,
                   const ProgressFn& progress);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_H_
