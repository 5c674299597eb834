// The shadow verifier's queue, sampling and worker.
#include "server/shadow/shadow_verifier.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <type_traits>
#include <variant>
#include <vector>

#include "nlohmann/json.hpp"
#include "prometheus/family.h"
#include "proto/batch_answer_fields.h"
#include "verify/joints_verifier.h"
#include "verify/verifier_3d.h"
#include "verify_suite/case_files.h"
#include "verify_suite/proto_convert.h"

namespace ik::server {
namespace {

// Uniform in [0, 1) from a per-thread generator: no shared state, so sampling
// costs the request path nothing but a few multiplications.
double Uniform01() {
  thread_local std::uint64_t state =
      std::hash<std::thread::id>{}(std::this_thread::get_id()) ^
      static_cast<std::uint64_t>(
          std::chrono::steady_clock::now().time_since_epoch().count());
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1p-53;
}

}  // namespace

// Dmitry Vyukov's bounded multi-producer queue: a push is one CAS on the
// enqueue position and never waits for the consumer or another producer (a
// full queue, or a cell still being read, fails the push instead).
class ShadowVerifier::Queue {
 public:
  explicit Queue(std::size_t capacity)
      : cells_(std::max<std::size_t>(capacity, 1)) {
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      cells_[i].sequence.store(i, std::memory_order_relaxed);
    }
  }

  bool TryPush(const Item& item) {
    std::size_t pos = enqueue_pos_.load(std::memory_order_relaxed);
    while (true) {
      Cell& cell = cells_[pos % cells_.size()];
      const std::size_t seq = cell.sequence.load(std::memory_order_acquire);
      const auto diff =
          static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos);
      if (diff == 0) {
        if (enqueue_pos_.compare_exchange_weak(pos, pos + 1,
                                               std::memory_order_relaxed)) {
          cell.item = item;
          cell.sequence.store(pos + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // full
      } else {
        pos = enqueue_pos_.load(std::memory_order_relaxed);
      }
    }
  }

  // Single consumer.
  bool TryPop(Item* item) {
    const std::size_t pos = dequeue_pos_;
    Cell& cell = cells_[pos % cells_.size()];
    const std::size_t seq = cell.sequence.load(std::memory_order_acquire);
    if (static_cast<std::ptrdiff_t>(seq) -
            static_cast<std::ptrdiff_t>(pos + 1) <
        0) {
      return false;  // empty, or the producer has not finished writing
    }
    *item = cell.item;
    cell.sequence.store(pos + cells_.size(), std::memory_order_release);
    dequeue_pos_ = pos + 1;
    return true;
  }

 private:
  struct Cell {
    std::atomic<std::size_t> sequence{0};
    Item item;
  };
  std::vector<Cell> cells_;
  alignas(64) std::atomic<std::size_t> enqueue_pos_{0};
  alignas(64) std::size_t dequeue_pos_ = 0;
};

ShadowVerifier::ShadowVerifier(const Options& options,
                               prometheus::Registry& registry)
    : options_(options) {
  options_.sample_fraction = std::clamp(
      std::isnan(options.sample_fraction) ? 0.0 : options.sample_fraction, 0.0,
      1.0);
  auto& verifications = prometheus::BuildCounter()
                            .Name("ik_verifications_total")
                            .Help(
                                "Live answers re-derived by the shadow "
                                "verifier, by verdict")
                            .Register(registry);
  pass_counter_ = &verifications.Add({{"result", "pass"}});
  fail_counter_ = &verifications.Add({{"result", "fail"}});
  dropped_counter_ = &prometheus::BuildCounter()
                          .Name("ik_verification_dropped_total")
                          .Help(
                              "Sampled answers dropped because the shadow "
                              "verifier's queue was full")
                          .Register(registry)
                          .Add({});
  duration_ = &prometheus::BuildHistogram()
                   .Name("ik_verification_duration_seconds")
                   .Help("Time to verify one sampled answer")
                   .Register(registry)
                   .Add({}, prometheus::Histogram::BucketBoundaries{
                                1e-6, 2.5e-6, 5e-6, 1e-5, 2.5e-5, 5e-5, 1e-4,
                                2.5e-4, 5e-4, 1e-3, 1e-2, 0.1});
  if (options_.sample_fraction > 0.0) {
    queue_ = std::make_unique<Queue>(options_.queue_capacity);
    paused_ = options_.start_paused;
    worker_ = std::thread([this] { Run(); });
  }
}

ShadowVerifier::~ShadowVerifier() {
  if (!worker_.joinable()) return;
  stop_ = true;
  paused_ = false;
  signal_.fetch_add(1);
  signal_.notify_one();
  worker_.join();
}

bool ShadowVerifier::Sample() {
  return options_.sample_fraction >= 1.0 ||
         Uniform01() < options_.sample_fraction;
}

bool ShadowVerifier::TryEnqueue(const Item& item) {
  if (!queue_->TryPush(item)) return false;
  queued_.fetch_add(1);
  signal_.fetch_add(1, std::memory_order_release);
  signal_.notify_one();
  return true;
}

void ShadowVerifier::Drop(std::uint64_t count) {
  dropped_.fetch_add(count);
  dropped_counter_->Increment(static_cast<double>(count));
}

void ShadowVerifier::Offer(const Item& item) {
  if (!TryEnqueue(item)) Drop(1);
}

void ShadowVerifier::MaybeVerify(const v1::SolveRequest& request,
                                 const v1::SolveResponse& response) {
  if (!enabled() || !Sample()) return;
  Offer(PlanarItem{verify::CaseFromRequest(request),
                   verify::ClaimFromResponse(response), false});
}

void ShadowVerifier::MaybeVerify(const v1::Solve3Request& request,
                                 const v1::Solve3Response& response) {
  if (!enabled() || !Sample()) return;
  Offer(SpatialItem{verify::Case3FromRequest(request),
                    verify::Claim3FromResponse(response)});
}

void ShadowVerifier::MaybeVerify(const v1::SolveJointsRequest& request,
                                 const v1::SolveJointsResponse& response) {
  if (!enabled() || !Sample()) return;
  Offer(JointsItem{verify::JointsCaseFromRequest(request),
                   verify::JointsClaimFromResponse(response)});
}

void ShadowVerifier::MaybeVerifyBatch(const v1::SolveBatchRequest& request,
                                      const v1::SolveBatchResponse& response) {
  if (!enabled()) return;
  // A claim needs the pose and miss distance: an answer without them (see
  // answer_fields) has nothing to check.
  if (!SelectBatchAnswer(request.answer_fields()).HasPose()) return;
  const std::size_t n = static_cast<std::size_t>(
      std::min(request.target_x_size(), request.target_y_size()));
  const double f = options_.sample_fraction;
  // Jump straight to the next sampled target (geometric gaps), so the cost is
  // proportional to the number sampled.
  const auto next = [f](std::size_t i) -> std::size_t {
    if (f >= 1.0) return i + 1;
    const double u = 1.0 - Uniform01();  // (0, 1]
    const double gap = std::floor(std::log(u) / std::log1p(-f));
    return gap >= 1e18 ? SIZE_MAX : i + 1 + static_cast<std::size_t>(gap);
  };
  std::uint64_t unqueued = 0;
  for (std::size_t i = next(static_cast<std::size_t>(-1)); i < n; i = next(i)) {
    if (unqueued > 0) {
      // The queue was full a moment ago: drop the rest of this batch's
      // samples without copying them, so a huge batch costs the request
      // path little more than its sampling.
      if (f >= 1.0) {
        unqueued += n - i;
        break;
      }
      ++unqueued;
      continue;
    }
    std::optional<verify::Claim> claim = verify::ClaimFromBatch(response, i);
    if (!claim) {
      // A response shorter than its request: itself a wrong answer.
      claim = verify::Claim{};
      claim->miss_distance = NAN;
    }
    if (!TryEnqueue(
            PlanarItem{verify::CaseFromBatch(request, i), *claim, true})) {
      unqueued = 1;
    }
  }
  if (unqueued > 0) Drop(unqueued);
}

void ShadowVerifier::Flush() {
  if (!enabled()) return;
  while (true) {
    const std::uint64_t done = completed_.load();
    if (done >= queued_.load()) return;
    completed_.wait(done);
  }
}

void ShadowVerifier::Resume() {
  paused_ = false;
  signal_.fetch_add(1);
  signal_.notify_one();
}

void ShadowVerifier::Run() {
  Item item;
  while (true) {
    const std::uint64_t signal = signal_.load(std::memory_order_acquire);
    if (!paused_ && queue_->TryPop(&item)) {
      const auto start = std::chrono::steady_clock::now();
      const verify::VerifierOptions& o = options_.verifier;
      const verify::Report report = std::visit(
          [&o](const auto& sampled) {
            using T = std::decay_t<decltype(sampled)>;
            if constexpr (std::is_same_v<T, PlanarItem>) {
              return verify::Verify(o, sampled.c, sampled.claim);
            } else if constexpr (std::is_same_v<T, SpatialItem>) {
              return verify::Verify3(o, sampled.c, sampled.claim);
            } else {
              return verify::VerifyJoints(o, sampled.c, sampled.claim);
            }
          },
          item);
      duration_->Observe(std::chrono::duration<double>(
                             std::chrono::steady_clock::now() - start)
                             .count());
      Report(item, report);
      completed_.fetch_add(1);
      completed_.notify_all();
      continue;
    }
    if (stop_ && !paused_ && queued_.load() == completed_.load()) return;
    signal_.wait(signal, std::memory_order_acquire);
  }
}

void ShadowVerifier::Report(const Item& item, const verify::Report& report) {
  if (report.passed()) {
    passed_.fetch_add(1);
    pass_counter_->Increment();
    return;
  }
  failed_.fetch_add(1);
  fail_counter_->Increment();
  const std::uint64_t n = logged_.fetch_add(1);
  if (n > options_.max_logged_failures) return;
  std::string line;
  if (n == options_.max_logged_failures) {
    line = nlohmann::json{
        {"event", "ik_verification_failures_suppressed"},
        {"after",
         n}}.dump();
  } else {
    const std::string name = "shadow_" + std::to_string(failed_.load());
    nlohmann::json j;
    if (const auto* planar = std::get_if<PlanarItem>(&item)) {
      j = verify::CaseToJson({name, planar->c});
      j["rpc"] = planar->from_batch ? "SolveBatch" : "Solve";
      j["claim"] = verify::ClaimToJson(planar->claim);
    } else if (const auto* spatial = std::get_if<SpatialItem>(&item)) {
      j["name"] = name;
      j["rpc"] = "Solve3";
      j["case3"] = verify::Case3ToJson(spatial->c);
      j["claim"] = verify::Claim3ToJson(spatial->claim);
    } else {
      const auto& joints = std::get<JointsItem>(item);
      j["name"] = name;
      j["rpc"] = "SolveJoints";
      j["joints_case"] = verify::JointsCaseToJson(joints.c);
      j["claim"] = verify::JointsClaimToJson(joints.claim);
    }
    j["event"] = "ik_verification_failure";
    j["expected"] = verify::OutcomeName(report.expected_outcome);
    j["edge_class"] = verify::EdgeClassName(report.edge_class);
    nlohmann::json failures = nlohmann::json::array();
    for (const verify::Failure& f : report.failures) {
      failures.push_back(
          {{"check", verify::CheckName(f.check)}, {"message", f.message}});
    }
    j["failures"] = std::move(failures);
    line = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  if (options_.failure_log) {
    options_.failure_log(line);
  } else {
    line += '\n';
    std::fwrite(line.data(), 1, line.size(), stderr);
  }
}

}  // namespace ik::server
