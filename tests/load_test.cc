// Bounded load against one real ikd with the real `ik load`: no errors, answers
// spot-checked against the solver while the load runs, and ikd's memory
// measured before and after.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "tests/hardening_util.h"
#include "tests/process_util.h"

namespace ik {
namespace {

using std::chrono::seconds;
using testing::BinaryPath;
using testing::DeadlineIn;
using testing::IkdProcess;
using testing::OwnChannel;
using testing::ProcessResult;
using testing::RunProcess;

constexpr int kConcurrency = 16;
// ikd's RSS may grow by at most this over all the measured runs, in MiB,
// counted from after a warm-up pass of every mode: the warm-up pays for what
// a first load costs once (gRPC's threads and buffers, allocator caches, and
// under ASan each new thread's fake stack), so what is left is growth.
constexpr long kMaxRssGrowthMib = 50;
// Minor page faults ikd may take per 10k-target SolveBatch call after the
// warm-up (glibc's default thresholds cost ~190).
constexpr double kMaxBatchPageFaultsPerCall = 20;

// "name: <number>" from `ik load`'s report, or -1.
double ReportValue(const std::string& report, const std::string& name) {
  const std::regex line(name + R"(:\s+([0-9.]+))");
  std::smatch match;
  return std::regex_search(report, match, line) ? std::stod(match[1]) : -1.0;
}

// The "p50=... p90=... p99=... p99.9=... max=..." of `ik load`'s latency
// line (us).
std::string LatencyText(const std::string& report) {
  const std::regex line(R"(latency_us:\s+(\S+ \S+ \S+ \S+ \S+))");
  std::smatch match;
  return std::regex_search(report, match, line) ? match[1].str() : "?";
}

// Checks answers over its own connection while the load runs: a Solve and a
// small SolveBatch in turn, until `stop`.
struct SpotChecker {
  std::atomic<int> checked{0};
  std::atomic<int> wrong{0};
  std::atomic<int> failed{0};

  void Run(const std::string& address, const std::atomic<bool>& stop) {
    auto stub = v1::IkService::NewStub(OwnChannel(address));
    for (std::size_t i = 0; !stop; ++i) {
      grpc::ClientContext context;
      context.set_deadline(DeadlineIn(seconds(10)));
      grpc::Status status;
      bool correct = false;
      if (i % 2 == 0) {
        const v1::SolveRequest request = testing::TestSolveRequest(i);
        v1::SolveResponse response;
        status = stub->Solve(&context, request, &response);
        correct = status.ok() && testing::SolveIsCorrect(request, response);
      } else {
        const v1::SolveBatchRequest request =
            testing::TestBatchRequest(257, i * 257);
        v1::SolveBatchResponse response;
        status = stub->SolveBatch(&context, request, &response);
        correct = status.ok() && testing::BatchIsCorrect(request, response);
      }
      if (!status.ok()) {
        ++failed;
      } else if (!correct) {
        ++wrong;
      } else {
        ++checked;
      }
    }
  }
};

TEST(LoadTest, ManyClientsForAFixedTimeWithoutErrorsOrGrowth) {
  // Four workers with a queue of 16 hold 16 concurrent large batches, so no
  // call should be refused as busy.
  IkdProcess ikd({"--threads", "4", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const long rss_idle = testing::VmRssKib(ikd.pid());
  ASSERT_GT(rss_idle, 0);

  struct Run {
    std::string rpc;
    std::string duration;
    std::string batch_size;
  };
  const auto load = [&ikd](const Run& run) {
    return RunProcess(
        {BinaryPath("client/ik"), "load", "--rpc", run.rpc, "--concurrency",
         std::to_string(kConcurrency), "--duration", run.duration,
         "--batch-size", run.batch_size, "--max-calls", "2000000",
         "--timeout-seconds", "10", "--server", ikd.grpc_address()},
        "", seconds(60));
  };
  for (const Run& warm_up :
       {Run{"solve", "500ms", "1"}, Run{"batch", "500ms", "10000"},
        Run{"stream", "500ms", "1"}}) {
    const ProcessResult result = load(warm_up);
    ASSERT_EQ(result.exit_code, 0) << result.stdout_text << result.stderr_text;
  }
  const long rss_before = testing::VmRssKib(ikd.pid());
  ASSERT_GT(rss_before, 0);

  const Run runs[] = {
      {"solve", "3s", "1"}, {"batch", "3s", "10000"}, {"stream", "2s", "1"}};
  for (const Run& run : runs) {
    const long faults_before = testing::MinorFaults(ikd.pid());
    SpotChecker checker;
    std::atomic<bool> stop{false};
    std::thread checking([&] { checker.Run(ikd.grpc_address(), stop); });
    const ProcessResult result = load(run);
    stop = true;
    checking.join();
    EXPECT_EQ(result.exit_code, 0) << result.stdout_text << result.stderr_text;
    EXPECT_EQ(ReportValue(result.stdout_text, "errors"), 0)
        << result.stdout_text;
    const double calls_per_second = ReportValue(result.stdout_text, "calls/s");
    EXPECT_GT(calls_per_second, 0) << result.stdout_text;
    const double faults_per_call =
        (testing::MinorFaults(ikd.pid()) - faults_before) /
        std::max(1.0, ReportValue(result.stdout_text, "calls"));
    // ikd keeps large message buffers for reuse (common/allocator_tuning.h);
    // with glibc's defaults a 10k-target batch call costs ~190 page faults.
    // ASan brings its own allocator, which the tuning does not reach.
    if (run.rpc == "batch" && !ik::kAddressSanitizerBuild) {
      EXPECT_LT(faults_per_call, kMaxBatchPageFaultsPerCall)
          << "the allocator hands large buffers back to the kernel";
    }
    EXPECT_GT(checker.checked, 0);
    EXPECT_EQ(checker.wrong, 0);
    EXPECT_EQ(checker.failed, 0);
    std::printf(
        "load %s: concurrency %d, %.0f calls/s, %.0f targets/s, "
        "latency us %s; %d answers spot-checked; ikd RSS %ld MiB, %.1f page "
        "faults per call\n",
        run.rpc.c_str(), kConcurrency, calls_per_second,
        ReportValue(result.stdout_text, "targets/s"),
        LatencyText(result.stdout_text).c_str(), checker.checked.load(),
        testing::VmRssKib(ikd.pid()) / 1024, faults_per_call);
  }
  const long rss_after = testing::VmRssKib(ikd.pid());
  std::printf(
      "ikd RSS: %ld MiB idle, %ld MiB after the warm-up, %ld MiB "
      "after\n",
      rss_idle / 1024, rss_before / 1024, rss_after / 1024);
  EXPECT_LT((rss_after - rss_before) / 1024,
            kMaxRssGrowthMib + testing::kSanitizerRssAllowanceMib);
  EXPECT_EQ(ikd.Stop(SIGTERM), 0);
}

}  // namespace
}  // namespace ik
