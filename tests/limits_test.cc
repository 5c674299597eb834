// ikd's limits, against a live ikd process: message sizes both ways, calls
// per connection, the memory quota under a flood, and a long batch that
// stops when its client gives up.
#include <atomic>
#include <climits>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/ikd_server.h"
#include "tests/hardening_util.h"
#include "tests/process_util.h"

namespace ik {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using testing::DeadlineIn;
using ::testing::HasSubstr;
using testing::IkdProcess;
using testing::OwnChannel;
using testing::RequestsKey;
using testing::SampleValue;
using testing::ScrapeMetrics;
using testing::TestBatchRequest;
using testing::TestSolveRequest;
using testing::WaitUntil;

// The largest answer of each size: every double present, the largest
// outcome value, so no field can be shorter.
v1::SolveBatchResponse LargestResponse(int n) {
  v1::SolveBatchResponse response;
  for (int i = 0; i < n; ++i) {
    response.add_outcome(v1::Outcome_MAX);
    response.add_shoulder_angle(-3.0);
    response.add_elbow_angle(-3.0);
    response.add_miss_distance(1e300);
    response.add_end_x(-1e300);
    response.add_end_y(-1e300);
  }
  return response;
}

TEST(MessageLimitsTest, SendLimitHoldsTheLargestAnswerWithLittleToSpare) {
  for (int n : {0, 1, 1000, 1 << 18}) {
    const std::size_t bytes = LargestResponse(n).ByteSizeLong();
    const std::size_t limit = server::MaxSendMessageBytes(n);
    EXPECT_LE(bytes, limit) << n;
    // Sized for the answer, not "unlimited": the slack is the headroom.
    EXPECT_LE(limit - bytes, 64u * 1024u) << n;
  }
  // The request side too: two packed doubles per target.
  v1::SolveBatchRequest request = TestBatchRequest(1 << 18);
  EXPECT_LE(request.ByteSizeLong(), server::MaxReceiveMessageBytes(1 << 18));
  // At the largest --max-batch both limits still fit gRPC's int.
  EXPECT_LE(server::MaxSendMessageBytes(server::MaxBatchLimit()),
            static_cast<std::size_t>(INT_MAX));
  EXPECT_LE(server::MaxReceiveMessageBytes(server::MaxBatchLimit()),
            static_cast<std::size_t>(INT_MAX));
}

TEST(MessageLimitsTest, FullSizeBatchIsAnsweredUnderTheSendLimit) {
  // The answer (41 B/target) is far larger than the request (16 B/target):
  // a send limit sized like the receive limit would refuse it.
  constexpr int kMaxBatch = 300'000;
  IkdProcess ikd(
      {"--max-batch", std::to_string(kMaxBatch), "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  const v1::SolveBatchRequest batch = TestBatchRequest(kMaxBatch);
  v1::SolveBatchResponse response;
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(60)));
  const grpc::Status status = stub->SolveBatch(&context, batch, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(response.ByteSizeLong(), server::MaxReceiveMessageBytes(kMaxBatch));
  EXPECT_TRUE(testing::BatchIsCorrect(batch, response, 997));
}

TEST(MessageLimitsTest, OversizeRequestIsResourceExhaustedNamingTheLimit) {
  IkdProcess ikd({"--max-batch", "1000", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  const v1::SolveBatchRequest big = TestBatchRequest(10'000);
  v1::SolveBatchResponse response;
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(30)));
  const grpc::Status status = stub->SolveBatch(&context, big, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  // gRPC 1.51's own message, refused before the request is parsed: "Received
  // message larger than max (<size> vs. <limit>)".
  EXPECT_THAT(
      status.error_message(),
      HasSubstr("Received message larger than max (" +
                std::to_string(big.ByteSizeLong()) + " vs. " +
                std::to_string(server::MaxReceiveMessageBytes(1000)) + ")"));
  // The server is unaffected, on the same connection.
  const v1::SolveBatchRequest fits = TestBatchRequest(1000);
  grpc::ClientContext again;
  again.set_deadline(DeadlineIn(seconds(30)));
  ASSERT_TRUE(stub->SolveBatch(&again, fits, &response).ok());
  EXPECT_TRUE(testing::BatchIsCorrect(fits, response));
}

TEST(ConcurrencyLimitsTest, CallsPerConnectionAreBoundedAndTheRestQueue) {
  IkdProcess ikd({"--max-concurrent-streams", "2", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto channel = OwnChannel(ikd.grpc_address());
  auto stub = v1::IkService::NewStub(channel);
  grpc::ClientContext contexts[2];
  std::unique_ptr<grpc::ClientReaderWriter<v1::SolveRequest, v1::SolveResponse>>
      streams[2];
  for (int i = 0; i < 2; ++i) {
    contexts[i].set_deadline(DeadlineIn(seconds(60)));
    streams[i] = stub->SolveStream(&contexts[i]);
    ASSERT_TRUE(testing::StreamRoundTripIsCorrect(streams[i].get(), i));
  }
  const v1::SolveRequest request = TestSolveRequest(7);
  v1::SolveResponse response;
  {
    // Both slots taken: a third call on this connection waits for one (the
    // client queues it) and runs out of time.
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(milliseconds(500)));
    EXPECT_EQ(stub->Solve(&context, request, &response).error_code(),
              grpc::StatusCode::DEADLINE_EXCEEDED);
  }
  {
    // The bound is per connection: another connection is served at once.
    auto other = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(seconds(10)));
    ASSERT_TRUE(other->Solve(&context, request, &response).ok());
    EXPECT_TRUE(testing::SolveIsCorrect(request, response));
  }
  // A queued call goes ahead as soon as a slot frees.
  std::atomic<bool> queued_ok{false};
  std::thread queued([&] {
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(seconds(20)));
    v1::SolveResponse answer;
    queued_ok = stub->Solve(&context, request, &answer).ok() &&
                testing::SolveIsCorrect(request, answer);
  });
  ASSERT_TRUE(streams[0]->WritesDone());
  EXPECT_TRUE(streams[0]->Finish().ok());
  queued.join();
  EXPECT_TRUE(queued_ok);
  EXPECT_TRUE(testing::StreamRoundTripIsCorrect(streams[1].get(), 9));
  streams[1]->WritesDone();
  EXPECT_TRUE(streams[1]->Finish().ok());
}

TEST(ConcurrencyLimitsTest, FloodIsRefusedInPartInBoundedMemory) {
  // Many connections uploading large batches at once: more bytes in transit
  // than the 8 MiB quota, more batches than one worker's queue. gRPC 1.51
  // relieves quota pressure by cancelling streams (RESOURCE_EXHAUSTED,
  // "Received RST_STREAM with error code 11") and by sending GOAWAY on
  // connections (UNAVAILABLE, "GOAWAY received"); the full worker queue
  // answers RESOURCE_EXHAUSTED "server busy". All three say "retry later".
  constexpr int kBatch = 250'000;  // 4 MB request, 10 MB answer
  constexpr int kClients = 8;
  constexpr int kCallsEach = 3;
  IkdProcess ikd({"--max-batch", std::to_string(kBatch), "--max-memory-mb", "8",
                  "--threads", "1", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const long rss_before = testing::VmRssKib(ikd.pid());
  ASSERT_GT(rss_before, 0);
  const v1::SolveBatchRequest batch = TestBatchRequest(kBatch);
  std::atomic<int> ok{0}, exhausted{0}, unavailable{0}, wrong{0}, ready{0};
  std::atomic<long> peak_rss{rss_before};
  std::atomic<bool> done{false};
  std::vector<std::string> failures(kClients);
  std::thread sampler([&] {
    while (!done) {
      peak_rss = std::max(peak_rss.load(), testing::VmRssKib(ikd.pid()));
      std::this_thread::sleep_for(milliseconds(5));
    }
  });
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
      // Start together, so the uploads overlap.
      ++ready;
      while (ready < kClients) std::this_thread::yield();
      for (int i = 0; i < kCallsEach; ++i) {
        grpc::ClientContext context;
        context.set_deadline(DeadlineIn(seconds(60)));
        v1::SolveBatchResponse response;
        const grpc::Status status =
            stub->SolveBatch(&context, batch, &response);
        if (status.ok() && testing::BatchIsCorrect(batch, response, 4999)) {
          ++ok;
        } else if (status.error_code() ==
                   grpc::StatusCode::RESOURCE_EXHAUSTED) {
          ++exhausted;
        } else if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
          ++unavailable;
        } else {
          ++wrong;
          failures[c] = std::to_string(status.error_code()) + ": " +
                        status.error_message();
        }
      }
    });
  }
  for (std::thread& t : clients) t.join();
  done = true;
  sampler.join();
  for (const std::string& f : failures) EXPECT_EQ(f, "");
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(ok + exhausted + unavailable, kClients * kCallsEach);
  EXPECT_GT(exhausted + unavailable, 0)
      << "the flood should have been refused in part";
  // In-transit bytes are bounded by the quota and queued batches by the
  // worker queue (1 running + 4 queued, ~14 MB each), whatever the flood.
  const long growth_mib = (peak_rss - rss_before) / 1024;
  EXPECT_LT(growth_mib, 256 + testing::kSanitizerRssAllowanceMib)
      << "peak RSS " << peak_rss / 1024 << " MiB";
  std::printf(
      "flood: %d ok, %d RESOURCE_EXHAUSTED, %d UNAVAILABLE; ikd RSS "
      "%ld MiB before, peak %ld MiB\n",
      ok.load(), exhausted.load(), unavailable.load(), rss_before / 1024,
      peak_rss.load() / 1024);
  // Afterwards the quota is free again: a lone full batch goes through.
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(60)));
  v1::SolveBatchResponse response;
  ASSERT_TRUE(stub->SolveBatch(&context, batch, &response).ok());
  EXPECT_TRUE(testing::BatchIsCorrect(batch, response, 997));
}

TEST(MemoryLimitsTest, QuotaTooSmallForOneFullBatchIsAStartupError) {
  const auto result =
      testing::RunProcess({testing::BinaryPath("server/ikd"), "--listen",
                           "127.0.0.1:0", "--metrics-listen", "", "--max-batch",
                           "1000000", "--max-memory-mb", "8"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text,
              HasSubstr("--max-memory-mb 8 cannot hold one --max-batch "
                        "request of 1000000 targets (16 MiB)"));
}

TEST(HardeningFlagsTest, HelpDocumentsEveryHardeningFlagWithItsDefault) {
  const auto result =
      testing::RunProcess({testing::BinaryPath("server/ikd"), "--help"});
  EXPECT_EQ(result.exit_code, 0);
  for (const char* flag :
       {"--max-concurrent-streams UINT:INT in [1 - 2147483647]=100",
        "--max-memory-mb UINT", "=1024", "--keepalive-seconds FLOAT", "=30",
        "--keepalive-timeout-seconds FLOAT:POSITIVE=10",
        "--max-connection-idle-seconds FLOAT:NONNEGATIVE=300",
        "--max-connection-age-seconds FLOAT:NONNEGATIVE=0", "--tls-cert FILE",
        "--tls-key FILE", "--tls-client-ca FILE", "send 41 B per target"}) {
    EXPECT_THAT(result.stdout_text, HasSubstr(flag));
  }
}

TEST(HardeningFlagsTest, BadLimitValuesAreStartupErrorsNamingTheFlag) {
  for (const auto& [flag, value] :
       std::vector<std::pair<std::string, std::string>>{
           {"--max-concurrent-streams", "0"},
           {"--keepalive-timeout-seconds", "0"},
           {"--keepalive-seconds", "-1"},
           {"--max-connection-idle-seconds", "nan"},
           {"--max-connection-age-seconds", "-5"}}) {
    const auto result = testing::RunProcess(
        {testing::BinaryPath("server/ikd"), "--listen", "127.0.0.1:0",
         "--metrics-listen", "", flag, value});
    EXPECT_NE(result.exit_code, 0) << flag << " " << value;
    EXPECT_THAT(result.stderr_text, HasSubstr(flag)) << value;
  }
}

// Calls of SolveBatch the server has finished, by any code.
double SolveBatchCalls(const testing::Samples& samples) {
  double total = 0.0;
  for (const auto& [key, value] : samples) {
    if (key.rfind("ik_rpc_requests_total{", 0) == 0 &&
        key.find("method=\"solve_batch\"") != std::string::npos) {
      total += value;
    }
  }
  return total;
}

constexpr char kBatchSecondsKey[] =
    "ik_rpc_duration_seconds_sum{method=\"solve_batch\"}";

// When, after the client started a call, ikd's solve_batch in-flight gauge
// first read 1 and then 0 again: the server's compute window, as seen from
// the client's clock.
struct ComputeWindow {
  double start_seconds = -1.0;
  double end_seconds = -1.0;
};

ComputeWindow MeasureComputeWindow(v1::IkService::Stub& stub,
                                   const std::string& metrics,
                                   const v1::SolveBatchRequest& batch) {
  const std::string in_flight = "ik_rpc_in_flight{method=\"solve_batch\"}";
  ComputeWindow window;
  std::atomic<bool> done{false};
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count();
  };
  std::thread poller([&] {
    while (!done) {
      const double value = SampleValue(ScrapeMetrics(metrics), in_flight);
      if (window.start_seconds < 0 && value >= 1) {
        window.start_seconds = since();
      } else if (window.start_seconds >= 0 && window.end_seconds < 0 &&
                 value < 1) {
        window.end_seconds = since();
      }
      std::this_thread::sleep_for(milliseconds(1));
    }
  });
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(60)));
  v1::SolveBatchResponse response;
  const grpc::Status status = stub.SolveBatch(&context, batch, &response);
  done = true;
  poller.join();
  EXPECT_TRUE(status.ok()) << status.error_message();
  return window;
}

// The code ikd recorded for the one SolveBatch finished since `before`
// ("" when none landed within 10 s).
std::string NextSolveBatchCode(const std::string& metrics,
                               const testing::Samples& before,
                               testing::Samples* after) {
  if (!WaitUntil(
          [&] {
            *after = ScrapeMetrics(metrics);
            return SolveBatchCalls(*after) >= SolveBatchCalls(before) + 1;
          },
          seconds(10))) {
    return "";
  }
  for (const char* code : {"ok", "cancelled", "deadline_exceeded"}) {
    const std::string key = RequestsKey("solve_batch", code);
    if (SampleValue(*after, key) > SampleValue(before, key)) return code;
  }
  return "other";
}

TEST(DeadlineTest, MillionTargetBatchStopsEarlyAtTheClientsDeadline) {
  IkdProcess ikd({"--threads", "1"});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::string metrics = ikd.metrics_address();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  const v1::SolveBatchRequest batch = TestBatchRequest(1'000'000);

  // A full run gives the compute window, as seen from the client's clock.
  testing::Samples before = ScrapeMetrics(metrics);
  const ComputeWindow window = MeasureComputeWindow(*stub, metrics, batch);
  testing::Samples after;
  ASSERT_EQ(NextSolveBatchCode(metrics, before, &after), "ok");
  const double full_seconds = SampleValue(after, kBatchSecondsKey) -
                              SampleValue(before, kBatchSecondsKey);
  ASSERT_GE(window.start_seconds, 0.0);
  ASSERT_GE(window.end_seconds, window.start_seconds);

  // The deadline should fall while the server is between chunks. Upload
  // time varies on a busy machine, so steer by what the server reports:
  // "ok" = the deadline came after the batch was done (earlier next time),
  // "deadline_exceeded" = before it started (later next time); once both
  // sides are known, bisect between them (the window is ~0.1 s here).
  double deadline = (window.start_seconds + window.end_seconds) / 2;
  const double step =
      std::max(0.01, (window.end_seconds - window.start_seconds) / 3);
  double too_early = -1.0, too_late = -1.0;
  std::string code;
  double cut_seconds = 0.0;
  for (int attempt = 0; attempt < 30 && code != "cancelled"; ++attempt) {
    before = after;
    grpc::ClientContext context;
    context.set_deadline(
        std::chrono::system_clock::now() +
        std::chrono::duration_cast<std::chrono::system_clock::duration>(
            std::chrono::duration<double>(deadline)));
    v1::SolveBatchResponse response;
    const grpc::Status status = stub->SolveBatch(&context, batch, &response);
    code = NextSolveBatchCode(metrics, before, &after);
    cut_seconds = SampleValue(after, kBatchSecondsKey) -
                  SampleValue(before, kBatchSecondsKey);
    std::printf(
        "deadline %.3f s (computed in [%.3f, %.3f] s): client %s, "
        "server %s after %.3f s\n",
        deadline, window.start_seconds, window.end_seconds,
        status.ok() ? "OK" : "DEADLINE_EXCEEDED", code.c_str(), cut_seconds);
    if (code == "cancelled") {
      EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
    } else if (code == "ok") {
      too_late = deadline;
      deadline = too_early >= 0.0 ? (too_early + too_late) / 2
                                  : std::max(0.005, deadline - step);
    } else {
      ASSERT_EQ(code, "deadline_exceeded");
      too_early = deadline;
      deadline = too_late >= 0.0 ? (too_early + too_late) / 2 : deadline + step;
    }
  }
  // CANCELLED comes only from the check between chunks: a call whose
  // deadline passed before it was computed is DEADLINE_EXCEEDED.
  EXPECT_EQ(code, "cancelled") << "the deadline never fell mid-batch";
  std::printf(
      "1M-target batch: %.3f s on the server in full, %.3f s when the "
      "deadline cut it\n",
      full_seconds, cut_seconds);
}

TEST(DeadlineTest, MillionTargetBatchStopsEarlyWhenTheClientCancels) {
  IkdProcess ikd({"--threads", "1"});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::string metrics = ikd.metrics_address();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  const v1::SolveBatchRequest batch = TestBatchRequest(1'000'000);
  const testing::Samples before = ScrapeMetrics(metrics);
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(60)));
  // Give up as soon as the server is computing (its in-flight gauge says so).
  std::thread canceller([&] {
    WaitUntil(
        [&] {
          return SampleValue(ScrapeMetrics(metrics),
                             "ik_rpc_in_flight{method=\"solve_batch\"}") >= 1;
        },
        seconds(30), milliseconds(1));
    context.TryCancel();
  });
  v1::SolveBatchResponse response;
  const grpc::Status status = stub->SolveBatch(&context, batch, &response);
  canceller.join();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED);
  testing::Samples after;
  EXPECT_EQ(NextSolveBatchCode(metrics, before, &after), "cancelled");
}

}  // namespace
}  // namespace ik
