// Graceful shutdown of a real ikd under load: SIGTERM flips health to
// NOT_SERVING, new calls get UNAVAILABLE, calls in flight finish, the process
// exits 0, and no client sees anything but a correct answer or UNAVAILABLE.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "tests/hardening_util.h"
#include "tests/process_util.h"

namespace ik {
namespace {

using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;
using std::chrono::milliseconds;
using std::chrono::seconds;
using testing::DeadlineIn;
using ::testing::HasSubstr;
using testing::IkdProcess;
using testing::OwnChannel;
using testing::TestBatchRequest;
using testing::TestSolveRequest;
using testing::WaitUntil;
using Clock = std::chrono::steady_clock;
using SolveStream =
    grpc::ClientReaderWriter<v1::SolveRequest, v1::SolveResponse>;

// Watches ik.v1.IkService's health on its own connection until the stream
// ends, recording every status it is sent.
class HealthWatcher {
 public:
  explicit HealthWatcher(const std::string& address)
      : stub_(grpc::health::v1::Health::NewStub(OwnChannel(address))) {
    context_.set_deadline(DeadlineIn(seconds(120)));
    HealthCheckRequest request;
    request.set_service("ik.v1.IkService");
    reader_ = stub_->Watch(&context_, request);
    thread_ = std::thread([this] {
      HealthCheckResponse response;
      while (reader_->Read(&response)) {
        std::lock_guard<std::mutex> lock(mutex_);
        seen_.push_back(response.status());
      }
      reader_->Finish();
    });
  }
  ~HealthWatcher() {
    context_.TryCancel();
    thread_.join();
  }

  bool Saw(HealthCheckResponse::ServingStatus status) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto s : seen_) {
      if (s == status) return true;
    }
    return false;
  }

 private:
  std::unique_ptr<grpc::health::v1::Health::Stub> stub_;
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReader<HealthCheckResponse>> reader_;
  std::mutex mutex_;
  std::vector<HealthCheckResponse::ServingStatus> seen_;
  std::thread thread_;
};

// What the load threads saw, over all of them.
struct LoadTally {
  std::atomic<int> ok{0};
  std::atomic<int> ok_after_signal{0};
  std::atomic<int> unavailable{0};
  std::mutex mutex;
  std::vector<std::string> failures;  // wrong answers and unexpected codes

  void Fail(const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex);
    if (failures.size() < 20) failures.push_back(what);
  }
};

// Alternates Solve, an inline SolveBatch and a worker-pool SolveBatch on its
// own connection, checking every answer, until `stop`, `max_calls` or the
// first UNAVAILABLE: like a client of a replicated service, it then goes to
// another replica.
void RunLoad(const std::string& address, int thread, int max_calls,
             const std::atomic<bool>& stop, const std::atomic<bool>& signalled,
             LoadTally* tally) {
  auto stub = v1::IkService::NewStub(OwnChannel(address));
  for (int i = 0; i < max_calls && !stop; ++i) {
    const std::size_t index = static_cast<std::size_t>(thread * 100000 + i);
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(seconds(30)));
    grpc::Status status;
    bool correct = false;
    if (i % 3 == 0) {
      const v1::SolveRequest request = TestSolveRequest(index);
      v1::SolveResponse response;
      status = stub->Solve(&context, request, &response);
      correct = status.ok() && testing::SolveIsCorrect(request, response);
    } else {
      const v1::SolveBatchRequest request =
          TestBatchRequest(i % 3 == 1 ? 100 : 50'000, index);
      v1::SolveBatchResponse response;
      status = stub->SolveBatch(&context, request, &response);
      correct = status.ok() && testing::BatchIsCorrect(request, response, 101);
    }
    if (status.ok()) {
      if (correct) {
        ++tally->ok;
        if (signalled) ++tally->ok_after_signal;
      } else {
        tally->Fail("wrong answer to call " + std::to_string(i));
      }
    } else if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
      ++tally->unavailable;
      return;
    } else {
      tally->Fail(std::string(i % 3 == 0 ? "Solve" : "SolveBatch") + " " +
                  std::to_string(i) + (signalled ? " after" : " before") +
                  " SIGTERM: code " + std::to_string(status.error_code()) +
                  ": " + status.error_message() + " (" +
                  context.debug_error_string() + ")");
    }
  }
}

TEST(GracefulShutdownTest, SigtermUnderLoadLosesNoAnsweredCall) {
  constexpr int kThreads = 6;
  constexpr int kMaxCallsEach = 20'000;
  // Long enough that nothing is still running at its end.
  IkdProcess ikd({"--grace-period-seconds", "30", "--threads", "2",
                  "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::string address = ikd.grpc_address();

  HealthWatcher watcher(address);
  ASSERT_TRUE(WaitUntil(
      [&] { return watcher.Saw(HealthCheckResponse::SERVING); }, seconds(10)));
  // A stream held open across the signal: ikd must keep serving it.
  auto held_stub = v1::IkService::NewStub(OwnChannel(address));
  grpc::ClientContext held_context;
  held_context.set_deadline(DeadlineIn(seconds(120)));
  std::unique_ptr<SolveStream> held = held_stub->SolveStream(&held_context);
  ASSERT_TRUE(testing::StreamRoundTripIsCorrect(held.get(), 1));

  LoadTally tally;
  std::atomic<bool> stop{false};
  std::atomic<bool> signalled{false};
  std::vector<std::thread> load;
  for (int t = 0; t < kThreads; ++t) {
    load.emplace_back(RunLoad, address, t, kMaxCallsEach, std::cref(stop),
                      std::cref(signalled), &tally);
  }
  // Mid-way: once the load is well under way.
  ASSERT_TRUE(WaitUntil([&] { return tally.ok >= 300; }, seconds(60)));
  const int ok_before = tally.ok;
  const auto signal_time = Clock::now();
  signalled = true;
  ASSERT_EQ(kill(ikd.pid(), SIGTERM), 0);

  // Health flips first, while ikd still runs (the held stream keeps it
  // draining).
  EXPECT_TRUE(
      WaitUntil([&] { return watcher.Saw(HealthCheckResponse::NOT_SERVING); },
                seconds(10)));
  {
    auto stub = v1::IkService::NewStub(OwnChannel(address));
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(seconds(10)));
    v1::SolveResponse response;
    const grpc::Status status =
        stub->Solve(&context, TestSolveRequest(2), &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE);
    EXPECT_EQ(status.error_message(),
              "ikd is shutting down; retry on another replica");
  }
  // The call in flight goes on being served, then ends normally.
  EXPECT_TRUE(testing::StreamRoundTripIsCorrect(held.get(), 3));
  EXPECT_TRUE(held->WritesDone());
  EXPECT_TRUE(held->Finish().ok());
  const auto held_closed = Clock::now();

  // With the stream closed nothing holds the drain; ikd exits 0. (Stop's
  // second SIGTERM is ignored by a draining ikd.)
  EXPECT_EQ(ikd.Stop(SIGTERM, seconds(40)), 0);
  const auto exited = Clock::now();
  stop = true;
  for (std::thread& t : load) t.join();

  for (const std::string& failure : tally.failures) ADD_FAILURE() << failure;
  EXPECT_EQ(tally.unavailable, kThreads);
  EXPECT_THAT(ikd.stderr_text(), HasSubstr("ikd: stopped"));
  const auto ms = [](Clock::duration d) {
    return std::chrono::duration_cast<milliseconds>(d).count();
  };
  std::printf(
      "shutdown: %d correct answers (%d before SIGTERM, %d after), %d "
      "UNAVAILABLE, %zu other; exit %ld ms after SIGTERM, %ld ms after the "
      "last call in flight ended\n",
      tally.ok.load(), ok_before, tally.ok_after_signal.load(),
      tally.unavailable.load(), tally.failures.size(),
      static_cast<long>(ms(exited - signal_time)),
      static_cast<long>(ms(exited - held_closed)));
}

TEST(GracefulShutdownTest, ClientsThatKeepCallingHoldTheDrainOnlyToTheGrace) {
  // Clients that ignore UNAVAILABLE keep ikd draining (it waits for them to
  // stop) until the grace deadline, then it stops anyway. Only then may gRPC
  // cancel a call that arrived as it stopped.
  constexpr double kGraceSeconds = 1.5;
  constexpr int kThreads = 3;
  IkdProcess ikd({"--grace-period-seconds", std::to_string(kGraceSeconds),
                  "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  std::atomic<bool> stop{false};
  std::atomic<int> ok{0};
  std::atomic<Clock::rep> signal_time{0};
  std::mutex mutex;
  std::vector<std::string> failures;
  std::vector<double> cancelled_at;  // seconds after SIGTERM
  std::vector<std::thread> clients;
  for (int t = 0; t < kThreads; ++t) {
    clients.emplace_back([&, t] {
      auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
      for (int i = 0; i < 1'000'000 && !stop; ++i) {
        const v1::SolveRequest request =
            TestSolveRequest(static_cast<std::size_t>(t * 1'000'000 + i));
        grpc::ClientContext context;
        context.set_deadline(DeadlineIn(seconds(10)));
        v1::SolveResponse response;
        const grpc::Status status = stub->Solve(&context, request, &response);
        const double since_signal =
            signal_time == 0 ? -1.0
                             : std::chrono::duration<double>(
                                   Clock::now().time_since_epoch() -
                                   Clock::duration(signal_time.load()))
                                   .count();
        std::lock_guard<std::mutex> lock(mutex);
        if (status.ok() && testing::SolveIsCorrect(request, response)) {
          ++ok;
        } else if (status.error_code() == grpc::StatusCode::CANCELLED &&
                   since_signal >= 0) {
          cancelled_at.push_back(since_signal);
        } else if (status.error_code() != grpc::StatusCode::UNAVAILABLE) {
          failures.push_back(std::to_string(status.error_code()) + ": " +
                             status.error_message());
        }
      }
    });
  }
  ASSERT_TRUE(WaitUntil([&] { return ok >= 300; }, seconds(60)));
  const auto start = Clock::now();
  signal_time = start.time_since_epoch().count();
  EXPECT_EQ(ikd.Stop(SIGTERM, seconds(20)), 0);
  const double exit_seconds =
      std::chrono::duration<double>(Clock::now() - start).count();
  stop = true;
  for (std::thread& t : clients) t.join();
  for (const std::string& failure : failures) ADD_FAILURE() << failure;
  EXPECT_GE(exit_seconds, kGraceSeconds * 0.95);
  EXPECT_LT(exit_seconds, kGraceSeconds + 3.0);
  for (double at : cancelled_at) EXPECT_GE(at, kGraceSeconds * 0.95);
  std::printf(
      "clients kept calling: ikd exited %.2f s after SIGTERM (grace "
      "%.1f s); %zu calls CANCELLED at the deadline\n",
      exit_seconds, kGraceSeconds, cancelled_at.size());
}

TEST(GracefulShutdownTest, GracePeriodBoundsTheDrain) {
  IkdProcess ikd({"--grace-period-seconds", "0.5", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(60)));
  std::unique_ptr<SolveStream> stream = stub->SolveStream(&context);
  ASSERT_TRUE(testing::StreamRoundTripIsCorrect(stream.get(), 1));
  // The client never closes its stream; the grace period ends the wait.
  const auto start = Clock::now();
  EXPECT_EQ(ikd.Stop(SIGTERM, seconds(10)), 0);
  const double seconds_taken =
      std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_GE(seconds_taken, 0.5);
  EXPECT_LT(seconds_taken, 5.0);
  v1::SolveResponse response;
  EXPECT_FALSE(stream->Read(&response));
  const grpc::Status status = stream->Finish();
  // Still running at the grace deadline: cancelled by the server (or its
  // connection gone).
  EXPECT_THAT(status.error_code(),
              ::testing::AnyOf(grpc::StatusCode::CANCELLED,
                               grpc::StatusCode::UNAVAILABLE))
      << status.error_message();
  std::printf(
      "stream left open: ikd exited %.2f s after SIGTERM (grace "
      "0.5 s); the stream ended %s\n",
      seconds_taken, status.error_message().c_str());
}

}  // namespace
}  // namespace ik
