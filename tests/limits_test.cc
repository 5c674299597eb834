// ikd's limits, against a live ikd process: message sizes both ways, calls
// per connection, the memory quota under a flood, and a long batch that
// stops when its client gives up.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/server_limits.h"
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

// The largest request and answer of every batch method against the message
// limits, without a process, are server/message_shapes_test.cc's
// (MessageLimitsTest.LimitsHoldTheLargestMessagesWithLittleToSpare); every
// method and option at --max-batch through a server,
// tests/batch_limits_test.cc.

TEST(MessageLimitsTest, FullSizeBatchIsAnsweredUnderTheSendLimit) {
  // The answer (41 B/target) is far larger than the request (16 B/target):
  // the send limit is sized for the largest answer, not like a request.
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
  EXPECT_GT(response.ByteSizeLong(), 2 * batch.ByteSizeLong());
  EXPECT_TRUE(testing::BatchIsCorrect(batch, response, 997));
}

// What a user tried first, against the ikd binary at the default
// --max-batch: a Solve3Batch of 1,000,000 targets with per-target poles and
// stretch, every array asked (48 MB in, 81 MB out), and a SolveBatch with
// stretch (seven arrays) are answered in full; 1,000,001 spatial targets are
// refused naming --max-batch, not by gRPC's message-size check.
TEST(MessageLimitsTest, DefaultMaxBatchIsAnsweredInFullOnEveryMethod) {
  constexpr int kDefaultMaxBatch = 1'000'000;
  IkdProcess ikd({"--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  v1::Solve3BatchRequest spatial;
  spatial.mutable_limb()->set_upper_length(104);
  spatial.mutable_limb()->set_lower_length(185);
  spatial.mutable_pole()->set_z(80);
  spatial.mutable_stretch()->set_enabled(true);
  spatial.mutable_stretch()->set_max_ratio(1.5);
  for (int i = 0; i < kDefaultMaxBatch; ++i) {
    const double t = static_cast<double>(i);
    spatial.add_target_x(std::cos(t) * (i % 350));
    spatial.add_target_y(std::sin(t) * (i % 300));
    spatial.add_target_z(std::cos(3 * t) * 100);
    spatial.add_pole_x(std::sin(t) * 50);
    spatial.add_pole_y(-30);
    spatial.add_pole_z(std::cos(t) * 50);
  }
  {
    v1::Solve3BatchResponse response;
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(seconds(60)));
    const grpc::Status status = stub->Solve3Batch(&context, spatial, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    for (const int size :
         {response.outcome_size(), response.elbow_x_size(),
          response.elbow_y_size(), response.elbow_z_size(),
          response.end_x_size(), response.end_y_size(), response.end_z_size(),
          response.elbow_angle_size(), response.miss_distance_size(),
          response.stretch_factor_size()}) {
      EXPECT_EQ(size, kDefaultMaxBatch);
    }
  }
  spatial.add_target_x(1);
  spatial.add_target_y(2);
  spatial.add_target_z(3);
  spatial.add_pole_x(0);
  spatial.add_pole_y(0);
  spatial.add_pole_z(1);
  {
    v1::Solve3BatchResponse response;
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(seconds(60)));
    const grpc::Status status = stub->Solve3Batch(&context, spatial, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_EQ(status.error_message(),
              "batch of 1000001 targets exceeds the server's --max-batch of "
              "1000000");
  }
  v1::SolveBatchRequest planar = TestBatchRequest(kDefaultMaxBatch);
  planar.mutable_stretch()->set_enabled(true);
  planar.mutable_stretch()->set_max_ratio(1.5);
  v1::SolveBatchResponse response;
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(60)));
  const grpc::Status status = stub->SolveBatch(&context, planar, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  for (const int size :
       {response.outcome_size(), response.shoulder_angle_size(),
        response.elbow_angle_size(), response.miss_distance_size(),
        response.end_x_size(), response.end_y_size(),
        response.stretch_factor_size()}) {
    EXPECT_EQ(size, kDefaultMaxBatch);
  }
}

TEST(MessageLimitsTest, OversizeRequestIsResourceExhaustedNamingTheLimit) {
  // --max-chains 50 keeps the chains' requests (547 B each) below 1,000
  // spatial targets': the limit is that of --max-batch.
  IkdProcess ikd(
      {"--max-batch", "1000", "--max-chains", "50", "--metrics-listen", ""});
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
  EXPECT_THAT(status.error_message(),
              HasSubstr("Received message larger than max (" +
                        std::to_string(big.ByteSizeLong()) + " vs. " +
                        std::to_string(server::MaxReceiveMessageBytes(
                            {.max_batch = 1000, .max_chains = 50})) +
                        ")"));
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
  // than the 12 MiB quota (the least that holds one --max-batch request of
  // the largest method), more batches than one worker's queue. gRPC 1.51
  // relieves quota pressure by cancelling streams (RESOURCE_EXHAUSTED,
  // "Received RST_STREAM with error code 11") and by sending GOAWAY on
  // connections (UNAVAILABLE, "GOAWAY received"); the full worker queue
  // answers RESOURCE_EXHAUSTED "server busy". All three say "retry later".
  constexpr int kBatch = 250'000;  // 4 MB request, 10 MB answer
  constexpr int kClients = 8;
  constexpr int kCallsEach = 3;
  IkdProcess ikd({"--max-batch", std::to_string(kBatch), "--max-memory-mb",
                  "12", "--threads", "1", "--metrics-listen", ""});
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
  // Afterwards ikd recovers: once the flood's connections are torn down
  // (asynchronously, so a client retrying "retry later" is what a user does)
  // a lone full batch goes through.
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  v1::SolveBatchResponse response;
  grpc::Status status;
  int attempts = 0;
  const bool answered = WaitUntil(
      [&] {
        ++attempts;
        grpc::ClientContext context;
        context.set_deadline(DeadlineIn(seconds(60)));
        status = stub->SolveBatch(&context, batch, &response);
        return status.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED &&
               status.error_code() != grpc::StatusCode::UNAVAILABLE;
      },
      seconds(30), milliseconds(200));
  ASSERT_TRUE(answered && status.ok())
      << attempts << " attempts, last " << status.error_code() << ": "
      << status.error_message();
  EXPECT_TRUE(testing::BatchIsCorrect(batch, response, 997));
  std::printf("lone batch after the flood: answered at attempt %d\n", attempts);
}

TEST(MemoryLimitsTest, QuotaTooSmallForOneFullBatchIsAStartupError) {
  const auto result =
      testing::RunProcess({testing::BinaryPath("server/ikd"), "--listen",
                           "127.0.0.1:0", "--metrics-listen", "", "--max-batch",
                           "1000000", "--max-memory-mb", "8"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text,
              HasSubstr("--max-memory-mb 8 cannot hold one --max-batch "
                        "request of 1000000 targets (46 MiB)"));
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
        "--tls-key FILE", "--tls-client-ca FILE",
        "receive 48 B and send 81 B per target",
        "--max-chains UINT:UINT in [1 - 3787333]=10000",
        "receive 547 B and send 567 B per chain"}) {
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

// Calls of `method` the server has finished, by any code.
double CallsRecorded(const testing::Samples& samples,
                     const std::string& method) {
  double total = 0.0;
  for (const auto& [key, value] : samples) {
    if (key.rfind("ik_rpc_requests_total{", 0) == 0 &&
        key.find("method=\"" + method + "\"") != std::string::npos) {
      total += value;
    }
  }
  return total;
}

// The code label ikd recorded for the one call of `method` finished since
// `before` ("" when none landed within `timeout`).
std::string NextCode(const std::string& metrics, const std::string& method,
                     const testing::Samples& before, testing::Samples* after,
                     std::chrono::milliseconds timeout = seconds(10)) {
  if (!WaitUntil(
          [&] {
            *after = ScrapeMetrics(metrics);
            return CallsRecorded(*after, method) >=
                   CallsRecorded(before, method) + 1;
          },
          timeout)) {
    return "";
  }
  const std::string prefix = "ik_rpc_requests_total{code=\"";
  const std::string suffix = "\",method=\"" + method + "\"}";
  for (const auto& [key, value] : *after) {
    if (key.rfind(prefix, 0) == 0 &&
        key.size() > prefix.size() + suffix.size() &&
        key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0 &&
        value > SampleValue(before, key)) {
      return key.substr(prefix.size(),
                        key.size() - prefix.size() - suffix.size());
    }
  }
  return "?";
}

constexpr char kBatchSecondsKey[] =
    "ik_rpc_duration_seconds_sum{method=\"solve_batch\"}";

// `from_now_seconds` from now, as a deadline.
std::chrono::system_clock::time_point DeadlineInSeconds(
    double from_now_seconds) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(
             std::chrono::duration<double>(from_now_seconds));
}

TEST(DeadlineTest, MillionTargetBatchStopsEarlyAtTheClientsDeadline) {
  IkdProcess ikd({"--threads", "1"});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::string metrics = ikd.metrics_address();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  v1::SolveBatchRequest batch = TestBatchRequest(1'000'000);
  // Joint limits take the solver's slower path: without them parsing the
  // 16 MB request takes longer than solving it, and the deadline would have
  // to hit a window of a few tens of milliseconds.
  batch.mutable_limits()->set_shoulder_min(-1.0);
  batch.mutable_limits()->set_shoulder_max(1.0);
  batch.mutable_limits()->set_elbow_min(-2.0);
  batch.mutable_limits()->set_elbow_max(2.0);

  // A full run gives this machine's times: the whole call as the client
  // sees it, and ikd's time on the batch.
  testing::Samples before = ScrapeMetrics(metrics);
  testing::Samples after;
  double call_seconds = 0.0;
  {
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(seconds(60)));
    v1::SolveBatchResponse response;
    const auto start = std::chrono::steady_clock::now();
    ASSERT_TRUE(stub->SolveBatch(&context, batch, &response).ok());
    call_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
  }
  ASSERT_EQ(NextCode(metrics, "solve_batch", before, &after), "ok");
  const double full_seconds = SampleValue(after, kBatchSecondsKey) -
                              SampleValue(before, kBatchSecondsKey);

  // The deadline must fall while ikd computes, after an upload and a parse
  // whose times vary. Bisect between deadlines known to be too early (0)
  // and too late (a full call), steered by what ikd reports for each try:
  // "ok" = the deadline came after the batch was done; DEADLINE_EXCEEDED
  // without a stopped batch, or no call at all = it came before the
  // computation began.
  const std::string stopped_key =
      "ik_batches_stopped_total{code=\"deadline_exceeded\"}";
  double too_early = 0.0;
  double too_late = call_seconds;
  bool stopped_mid_batch = false;
  double cut_seconds = 0.0;
  for (int attempt = 0; attempt < 40 && !stopped_mid_batch; ++attempt) {
    const double deadline = (too_early + too_late) / 2;
    before = after;
    grpc::ClientContext context;
    context.set_deadline(DeadlineInSeconds(deadline));
    v1::SolveBatchResponse response;
    const grpc::Status status = stub->SolveBatch(&context, batch, &response);
    const std::string code =
        NextCode(metrics, "solve_batch", before, &after, seconds(3));
    if (code.empty()) after = ScrapeMetrics(metrics);
    cut_seconds = SampleValue(after, kBatchSecondsKey) -
                  SampleValue(before, kBatchSecondsKey);
    const double stopped =
        SampleValue(after, stopped_key) - SampleValue(before, stopped_key);
    std::printf(
        "deadline %.3f s (full call %.3f s, %.3f s on ikd): client %s, "
        "ikd %s after %.3f s%s\n",
        deadline, call_seconds, full_seconds,
        status.ok() ? "OK" : "DEADLINE_EXCEEDED",
        code.empty() ? "(no call)" : code.c_str(), cut_seconds,
        stopped > 0 ? ", batch stopped between chunks" : "");
    if (code == "ok") {
      EXPECT_EQ(stopped, 0);
      too_late = deadline;
    } else if (code.empty() || (code == "deadline_exceeded" && stopped == 0)) {
      too_early = deadline;
    } else {
      // The only other outcome: the batch noticed the deadline between
      // chunks, stopped, and the call is DEADLINE_EXCEEDED (not CANCELLED).
      ASSERT_EQ(code, "deadline_exceeded");
      EXPECT_EQ(stopped, 1);
      EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
      stopped_mid_batch = true;
    }
    // A busy machine's noise can leave both bounds on one side of the
    // computation: open the interval again around its middle.
    if (too_late - too_early < call_seconds / 16) {
      too_early = std::max(0.0, too_early - call_seconds / 4);
      too_late += call_seconds / 4;
    }
  }
  EXPECT_TRUE(stopped_mid_batch) << "the deadline never fell mid-batch";
  std::printf(
      "1M-target batch: %.3f s on ikd in full, %.3f s when the deadline cut "
      "it\n",
      full_seconds, cut_seconds);
}

// A call that ends before its request arrives (here the client sends only
// its headers) still reaches ikd's handler, with no request bytes: ikd
// records it by what ended it, not as a request that does not parse.
TEST(DeadlineTest, CallEndedBeforeItsRequestArrivedIsRecordedByWhatEndedIt) {
  IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::string metrics = ikd.metrics_address();
  grpc::GenericStub stub(OwnChannel(ikd.grpc_address()));
  const struct {
    const char* path;
    const char* method;
  } methods[] = {{"/ik.v1.IkService/Solve", "solve"},
                 {"/ik.v1.IkService/SolveBatch", "solve_batch"}};
  for (const auto& m : methods) {
    for (const bool cancel : {false, true}) {
      SCOPED_TRACE(std::string(m.method) +
                   (cancel ? ", cancelled" : ", deadline"));
      const testing::Samples before = ScrapeMetrics(metrics);
      grpc::CompletionQueue queue;
      grpc::ClientContext context;
      context.set_deadline(
          DeadlineIn(cancel ? seconds(30) : milliseconds(300)));
      auto call = stub.PrepareCall(&context, m.path, &queue);
      void* tag = nullptr;
      bool ok = false;
      call->StartCall(reinterpret_cast<void*>(1));
      ASSERT_TRUE(queue.Next(&tag, &ok));
      ASSERT_TRUE(ok) << "the call's headers were not sent";
      if (cancel) {
        std::this_thread::sleep_for(milliseconds(300));
        context.TryCancel();
      }
      grpc::Status status;
      call->Finish(&status, reinterpret_cast<void*>(2));
      ASSERT_TRUE(queue.Next(&tag, &ok));
      EXPECT_EQ(status.error_code(), cancel
                                         ? grpc::StatusCode::CANCELLED
                                         : grpc::StatusCode::DEADLINE_EXCEEDED);
      testing::Samples after;
      EXPECT_EQ(NextCode(metrics, m.method, before, &after),
                cancel ? "cancelled" : "deadline_exceeded");
      queue.Shutdown();
      while (queue.Next(&tag, &ok)) {
      }
    }
  }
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
  EXPECT_EQ(NextCode(metrics, "solve_batch", before, &after), "cancelled");
}

}  // namespace
}  // namespace ik
