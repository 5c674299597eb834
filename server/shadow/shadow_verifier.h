// Live shadow verification: a sampled fraction of ikd's answers (planar,
// Solve3 and SolveJoints) is checked by the independent verifier
// (verify/verifier.h, verifier_3d.h, joints_verifier.h) on a background
// thread. It is
// the service's AnswerSampler (server/service/answer_sampler.h), injected by
// ikd's wiring, so that only this target links the verifier and Ceres.
//
// The request path only samples, copies the case and the answer (a few
// hundred doubles at most, no allocation) into a bounded lock-free queue, and
// returns;
// a full queue drops the sample and counts it. It never waits for the worker.
//
// Metrics (registered on `registry`, present even when disabled):
//   ik_verifications_total{result="pass"|"fail"}  verified answers
//   ik_verification_dropped_total                 samples dropped, queue full
//   ik_verification_duration_seconds              histogram, one verification
// Every failed verification is logged as one line (to stderr by default) in
// the `ik-verify --cases` JSONL format, with the answer and the failed checks
// as extra fields, so it can be replayed:
//   grep ik_verification_failure ikd.log > bad.jsonl
//   ik-verify --server HOST:PORT --cases bad.jsonl
// A spatial or joint-frame failure line carries its case as "case3" or
// "joints_case" (the SolveJoints request's proto JSON) instead; --cases reads
// planar cases only, so those lines are evidence, not a replayable file.
//
// Example (the service):
//   ShadowVerifier verifier({.sample_fraction = 0.01}, registry);
//   ... respond ...; verifier.MaybeVerify(request, response);
#ifndef IK_SERVER_SHADOW_VERIFIER_H_
#define IK_SERVER_SHADOW_VERIFIER_H_

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <variant>

#include "ik/v1/ik.pb.h"
#include "prometheus/counter.h"
#include "prometheus/histogram.h"
#include "prometheus/registry.h"
#include "server/service/answer_sampler.h"
#include "verify/types.h"
#include "verify/verifier.h"

namespace ik::server {

class ShadowVerifier : public AnswerSampler {
 public:
  struct Options {
    // Fraction of answers verified, in [0, 1] (clamped); 0 = off: no worker
    // thread, and the Maybe* calls return at once.
    double sample_fraction = 0;
    // Samples waiting for the worker; a full queue drops new ones. >= 1.
    std::size_t queue_capacity = 4096;

    // At most this many failure lines are logged, then one line saying that
    // further ones are counted only (a broken build must not flood the log).
    // Default 100.
    std::size_t max_logged_failures = 100;
    // Receives each failure line (no trailing newline); null writes the line
    // to stderr.
    std::function<void(const std::string& line)> failure_log;
    // For tests: the worker does not start verifying until Resume(), so a
    // test can fill the queue deterministically.
    bool start_paused = false;
    verify::VerifierOptions verifier;
  };

  // Registers the metrics and, when enabled, starts the worker thread.
  ShadowVerifier(const Options& options, prometheus::Registry& registry);
  // Verifies what is still queued, then joins the worker.
  ~ShadowVerifier() override;
  ShadowVerifier(const ShadowVerifier&) = delete;
  ShadowVerifier& operator=(const ShadowVerifier&) = delete;

  // Samples one answer of Solve or SolveStream. Call only with answers the
  // service sent (valid requests, status OK). Thread-safe, wait-free apart
  // from one notify; never blocks.
  void MaybeVerify(const v1::SolveRequest& request,
                   const v1::SolveResponse& response) override;
  // Samples each target of a SolveBatch answer independently (cost is
  // proportional to the number sampled, not to the batch; once the queue is
  // full the batch's remaining samples are counted as dropped uncopied).
  // A batch whose answer_fields leave out the angles, the end or the miss
  // distance is not sampled (there is no whole claim to check).
  // Thread-safe, never blocks.
  void MaybeVerifyBatch(const v1::SolveBatchRequest& request,
                        const v1::SolveBatchResponse& response) override;
  // Samples one Solve3 or Solve3Stream answer (Verify3, elbow_limits
  // included), and one SolveJoints answer or batch chain (VerifyJoints).
  // Thread-safe, never blocks.
  void MaybeVerify(const v1::Solve3Request& request,
                   const v1::Solve3Response& response) override;
  void MaybeVerify(const v1::SolveJointsRequest& request,
                   const v1::SolveJointsResponse& response) override;

  bool enabled() const { return worker_.joinable(); }
  // Waits until every sample queued so far has been verified. For tests.
  void Flush();
  // Starts a worker created with Options::start_paused.
  void Resume();

  // Totals since construction, as the metrics show them.
  std::uint64_t passed() const { return passed_.load(); }
  std::uint64_t failed() const { return failed_.load(); }
  std::uint64_t dropped() const { return dropped_.load(); }

 private:
  // One sampled answer and its case.
  struct PlanarItem {
    verify::Case c;
    verify::Claim claim;
    bool from_batch = false;
  };
  struct SpatialItem {
    verify::Case3 c;
    verify::Claim3 claim;
  };
  struct JointsItem {
    verify::JointsCase c;
    verify::JointsClaim claim;
  };
  using Item = std::variant<PlanarItem, SpatialItem, JointsItem>;
  class Queue;

  bool Sample();
  // False (and nothing queued) when the queue is full.
  bool TryEnqueue(const Item& item);
  // Samples one answer: enqueues it, or counts it dropped.
  void Offer(const Item& item);
  void Drop(std::uint64_t count);
  void Run();
  void Report(const Item& item, const verify::Report& report);

  Options options_;
  std::unique_ptr<Queue> queue_;
  prometheus::Counter* pass_counter_;
  prometheus::Counter* fail_counter_;
  prometheus::Counter* dropped_counter_;
  prometheus::Histogram* duration_;
  std::atomic<std::uint64_t> passed_{0};
  std::atomic<std::uint64_t> failed_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> logged_{0};
  // Samples queued and samples verified: Flush waits for them to meet.
  std::atomic<std::uint64_t> queued_{0};
  std::atomic<std::uint64_t> completed_{0};
  // Bumped on every push (and on stop/resume) to wake the worker.
  std::atomic<std::uint64_t> signal_{0};
  std::atomic<bool> paused_{false};
  std::atomic<bool> stop_{false};
  std::thread worker_;
};

}  // namespace ik::server

#endif  // IK_SERVER_SHADOW_VERIFIER_H_
