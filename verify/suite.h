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
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "verify/cases.h"
#include "verify/verifier.h"

namespace ik::verify {

// The path an answer came by: the API's RPCs, or in process the library's
// SolveTwoBone (kSolve), SolveTwoBoneBatch (kBatch) and SolveTwoBone3
// (kSolve3). Solve3Batch is not a path: its answer carries no bend_normal.
enum class Path { kSolve, kBatch, kStream, kSolve3, kStream3 };
// "Solve", "SolveBatch", "SolveStream", "Solve3", "Solve3Stream".
std::string_view PathName(Path path);

// What a case exercises, for the report's feature table.
enum class Feature {
  kPlanar,          // 2D, no limits, stretch or soften
  kLimits,          // 2D with joint limits
  kStretch,         // 2D with stretch enabled
  kSoften,          // 2D with soften > 0
  kSpatial,         // 3D (Solve3), no stretch or soften
  kSpatialStretch,  // 3D with stretch enabled
  kSpatialSoften,   // 3D with soften > 0
};
inline constexpr int kNumFeatures = 7;
// "planar", "limits", "stretch", "soften", "3d", "3d_stretch", "3d_soften".
std::string_view FeatureName(Feature feature);

struct PathResult {
  Path path = Path::kSolve;
  // False when the path gave no answer: `error` says why (an RPC status).
  bool answered = false;
  std::string error;
  Claim claim;    // planar cases
  Claim3 claim3;  // spatial cases (CaseResult::spatial set)
  Report report;  // valid when answered
};

struct CaseResult {
  // For a spatial case: its name, and as `c` the planar stand-in the reports
  // draw and classify (root at the origin, target at (d, 0), same lengths,
  // tolerance, stretch and soften).
  NamedCase named;
  // The Solve3 case, for a spatial case.
  std::optional<Case3> spatial;
  std::vector<PathResult> paths;
  // Paths that could not carry the case and were not asked (SolveBatch for a
  // reference direction other than +x or with limits/stretch/soften).
  std::vector<Path> skipped;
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
  Feature feature() const;
};

// A spatial case as a result to answer (named = its planar stand-in).
CaseResult SpatialResult(NamedCase3 named);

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

// The analytic library, called directly: Solve and SolveBatch paths for
// planar cases (SolveBatch without limits/stretch/soften), Solve3 for spatial.
std::unique_ptr<AnswerSource> InProcessSource();
// The analytic library's answer to `c` (SolveTwoBone), as a claim.
Claim AnalyticClaim(const Case& c);
// The analytic library's answer to a spatial case (SolveTwoBone3).
Claim3 AnalyticClaim3(const Case3& c);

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
// A live server over gRPC: Solve, SolveBatch and SolveStream paths for planar
// cases (SolveBatch without limits/stretch/soften), Solve3 and Solve3Stream
// for spatial ones.
// UNAVAILABLE when it cannot connect within options.connect_timeout.
absl::StatusOr<std::unique_ptr<AnswerSource>> ConnectToServer(
    const ServerOptions& options);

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

#endif  // IK_VERIFY_SUITE_H_
