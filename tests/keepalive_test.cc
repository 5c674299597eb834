// Connection lifetimes of a live ikd: a client that stops answering pings is
// dropped with its open stream, an idle connection is closed, an old one is
// closed after its grace period; live clients are not disturbed.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <thread>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "tests/hardening_util.h"
#include "tests/process_util.h"

namespace ik {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using testing::DeadlineIn;
using testing::IkdProcess;
using testing::OwnChannel;
using testing::SampleValue;
using testing::ScrapeMetrics;
using testing::TestSolveRequest;
using testing::WaitUntil;
using Clock = std::chrono::steady_clock;

constexpr char kStreamsInFlight[] = "ik_rpc_in_flight{method=\"solve_stream\"}";

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A TCP connection speaking just enough HTTP/2 to open a SolveStream and then
// play dead: it acknowledges SETTINGS and the first `pings_to_answer` PINGs,
// then answers none, as a client whose host vanished (or that hangs).
class PlayDeadClient {
 public:
  PlayDeadClient(const std::string& address, int pings_to_answer)
      : pings_to_answer_(pings_to_answer) {
    const std::size_t colon = address.rfind(':');
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(
        static_cast<std::uint16_t>(std::atoi(address.c_str() + colon + 1)));
    inet_pton(AF_INET, address.substr(0, colon).c_str(), &addr.sin_addr);
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0 ||
        connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      Close();
    }
  }
  ~PlayDeadClient() { Close(); }

  bool connected() const { return fd_ >= 0; }

  // Sends the connection preface, empty SETTINGS and the HEADERS that open
  // ik.v1.IkService/SolveStream as stream 1 (no message follows).
  bool OpenStream(const std::string& authority) {
    std::string out = "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n";
    out += Frame(kSettings, 0, 0, "");
    std::string block;
    for (const auto& [name, value] :
         {std::pair<std::string, std::string>{":method", "POST"},
          {":scheme", "http"},
          {":path", "/ik.v1.IkService/SolveStream"},
          {":authority", authority},
          {"content-type", "application/grpc"},
          {"te", "trailers"}}) {
      // HPACK literal without indexing, new name, no Huffman coding; every
      // string here is shorter than 127 bytes, so each length is one byte.
      block += '\0';
      block += static_cast<char>(name.size());
      block += name;
      block += static_cast<char>(value.size());
      block += value;
    }
    out += Frame(kHeaders, kEndHeaders, 1, block);
    return Send(out);
  }

  // Reads frames until the server closes the connection or `timeout`
  // passes, answering SETTINGS and the first PINGs, ignoring everything
  // else. Returns true on close.
  bool WaitForClose(milliseconds timeout) {
    const auto give_up = Clock::now() + timeout;
    std::string buffer;
    char chunk[16384];
    while (Clock::now() < give_up) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = read(fd_, chunk, sizeof chunk);
      if (n <= 0) return true;  // EOF or reset
      buffer.append(chunk, static_cast<std::size_t>(n));
      while (buffer.size() >= 9) {
        const std::size_t length =
            (static_cast<std::uint8_t>(buffer[0]) << 16) |
            (static_cast<std::uint8_t>(buffer[1]) << 8) |
            static_cast<std::uint8_t>(buffer[2]);
        if (buffer.size() < 9 + length) break;
        const auto type = static_cast<std::uint8_t>(buffer[3]);
        const auto flags = static_cast<std::uint8_t>(buffer[4]);
        if (type == kSettings && !(flags & kAck)) {
          Send(Frame(kSettings, kAck, 0, ""));
        } else if (type == kPing && !(flags & kAck)) {
          if (pings_answered_ < pings_to_answer_ && length == 8) {
            Send(Frame(kPing, kAck, 0, buffer.substr(9, 8)));
            ++pings_answered_;
          } else {
            ++pings_ignored_;
          }
        } else if (type == kGoaway) {
          ++goaways_;
        }
        buffer.erase(0, 9 + length);
      }
    }
    return false;
  }

  int pings_answered() const { return pings_answered_; }
  int pings_ignored() const { return pings_ignored_; }
  int goaways() const { return goaways_; }

 private:
  static constexpr std::uint8_t kHeaders = 0x1;
  static constexpr std::uint8_t kSettings = 0x4;
  static constexpr std::uint8_t kPing = 0x6;
  static constexpr std::uint8_t kGoaway = 0x7;
  static constexpr std::uint8_t kAck = 0x1;
  static constexpr std::uint8_t kEndHeaders = 0x4;

  static std::string Frame(std::uint8_t type, std::uint8_t flags,
                           std::uint32_t stream, const std::string& payload) {
    std::string frame;
    frame += static_cast<char>((payload.size() >> 16) & 0xff);
    frame += static_cast<char>((payload.size() >> 8) & 0xff);
    frame += static_cast<char>(payload.size() & 0xff);
    frame += static_cast<char>(type);
    frame += static_cast<char>(flags);
    for (int shift : {24, 16, 8, 0}) {
      frame += static_cast<char>((stream >> shift) & 0xff);
    }
    return frame + payload;
  }

  bool Send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n =
          send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }

  void Close() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }

  const int pings_to_answer_;
  int fd_ = -1;
  int pings_answered_ = 0;
  int pings_ignored_ = 0;
  int goaways_ = 0;
};

TEST(KeepaliveTest, ClientThatStopsAnsweringPingsIsDroppedWithItsStream) {
  IkdProcess ikd(
      {"--keepalive-seconds", "0.5", "--keepalive-timeout-seconds", "0.5"});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::string metrics = ikd.metrics_address();
  // It answers three pings first: ikd keeps probing a stream that carries
  // no data, not just once.
  PlayDeadClient dead(ikd.grpc_address(), 3);
  ASSERT_TRUE(dead.connected());
  ASSERT_TRUE(dead.OpenStream(ikd.grpc_address()));
  // The stream is open on the server, waiting for a message that never
  // comes.
  ASSERT_TRUE(WaitUntil(
      [&] {
        return SampleValue(ScrapeMetrics(metrics), kStreamsInFlight) == 1;
      },
      seconds(10)));
  const auto start = Clock::now();
  ASSERT_TRUE(dead.WaitForClose(seconds(15)))
      << "ikd kept a connection whose pings went unanswered";
  const double closed_after = SecondsSince(start);
  EXPECT_EQ(dead.pings_answered(), 3);
  EXPECT_GE(dead.pings_ignored(), 1);
  // The stream's resources go with the connection.
  EXPECT_TRUE(WaitUntil(
      [&] {
        return SampleValue(ScrapeMetrics(metrics), kStreamsInFlight) == 0;
      },
      seconds(10)));
  std::printf(
      "connection closed %.2f s after its stream opened (%d pings "
      "answered, %d not)\n",
      closed_after, dead.pings_answered(), dead.pings_ignored());
  EXPECT_EQ(ikd.Stop(SIGTERM), 0);
}

TEST(KeepaliveTest, LiveClientWithAnIdleStreamIsKept) {
  // A tight keepalive again, but a live client answers the pings. A gRPC
  // client reads its connection (and so answers pings) while a call waits on
  // it; with nothing waiting, gRPC C++ polls only every 5 s, which is why
  // --keepalive-timeout-seconds defaults to 10.
  IkdProcess ikd({"--keepalive-seconds", "0.2", "--keepalive-timeout-seconds",
                  "1", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(30)));
  auto stream = stub->SolveStream(&context);
  ASSERT_TRUE(testing::StreamRoundTripIsCorrect(stream.get(), 1));
  // A reader waits for the next answer while the stream idles for several
  // keepalive periods (this wait is the point of the test).
  const v1::SolveRequest request = TestSolveRequest(2);
  v1::SolveResponse response;
  bool read_ok = false;
  std::thread reader([&] { read_ok = stream->Read(&response); });
  // Longer than the first ping's time plus its timeout.
  std::this_thread::sleep_for(milliseconds(2000));
  EXPECT_TRUE(stream->Write(request));
  reader.join();
  ASSERT_TRUE(read_ok);
  EXPECT_TRUE(testing::SolveIsCorrect(request, response));
  stream->WritesDone();
  const grpc::Status status = stream->Finish();
  EXPECT_TRUE(status.ok()) << status.error_code() << ": "
                           << status.error_message();
  EXPECT_EQ(ikd.Stop(SIGTERM), 0);
}

TEST(ConnectionLifetimeTest, IdleConnectionIsClosed) {
  IkdProcess ikd(
      {"--max-connection-idle-seconds", "0.5", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto channel = OwnChannel(ikd.grpc_address());
  auto stub = v1::IkService::NewStub(channel);
  const v1::SolveRequest request = TestSolveRequest(3);
  v1::SolveResponse response;
  {
    grpc::ClientContext context;
    context.set_deadline(DeadlineIn(seconds(10)));
    ASSERT_TRUE(stub->Solve(&context, request, &response).ok());
  }
  ASSERT_EQ(channel->GetState(false), GRPC_CHANNEL_READY);
  // The server's GOAWAY moves the channel out of READY.
  const auto start = Clock::now();
  ASSERT_TRUE(
      channel->WaitForStateChange(GRPC_CHANNEL_READY, DeadlineIn(seconds(15))))
      << "the idle connection was not closed";
  const double closed_after = SecondsSince(start);
  EXPECT_NE(channel->GetState(false), GRPC_CHANNEL_READY);
  std::printf("idle connection closed after %.2f s\n", closed_after);
  // The client reconnects transparently for its next call.
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(10)));
  ASSERT_TRUE(stub->Solve(&context, request, &response).ok());
  EXPECT_TRUE(testing::SolveIsCorrect(request, response));
  EXPECT_EQ(ikd.Stop(SIGTERM), 0);
}

TEST(ConnectionLifetimeTest, ConnectionWithAnOpenStreamIsNotIdle) {
  IkdProcess ikd(
      {"--max-connection-idle-seconds", "0.3", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto channel = OwnChannel(ikd.grpc_address());
  auto stub = v1::IkService::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(30)));
  auto stream = stub->SolveStream(&context);
  ASSERT_TRUE(testing::StreamRoundTripIsCorrect(stream.get(), 1));
  // Several idle periods pass without a message (the wait is the test).
  EXPECT_FALSE(channel->WaitForStateChange(GRPC_CHANNEL_READY,
                                           DeadlineIn(milliseconds(1200))));
  EXPECT_TRUE(testing::StreamRoundTripIsCorrect(stream.get(), 2));
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ(ikd.Stop(SIGTERM), 0);
}

TEST(ConnectionLifetimeTest, OldConnectionIsClosedAfterAgePlusGrace) {
  IkdProcess ikd({"--max-connection-age-seconds", "0.5",
                  "--grace-period-seconds", "0.5", "--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto stub = v1::IkService::NewStub(OwnChannel(ikd.grpc_address()));
  const auto start = Clock::now();
  grpc::ClientContext context;
  context.set_deadline(DeadlineIn(seconds(20)));
  auto stream = stub->SolveStream(&context);
  ASSERT_TRUE(testing::StreamRoundTripIsCorrect(stream.get(), 1));
  // The stream stays idle; ikd ends it once the connection is past its age
  // and the grace period (gRPC adds up to 10% jitter to the age).
  v1::SolveResponse response;
  EXPECT_FALSE(stream->Read(&response));
  const grpc::Status status = stream->Finish();
  const double ended_after = SecondsSince(start);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE)
      << status.error_message();
  EXPECT_GE(ended_after, 0.8);
  EXPECT_LT(ended_after, 10.0);
  std::printf("stream on an old connection ended after %.2f s: %s\n",
              ended_after, status.error_message().c_str());
  // New calls go over a new connection.
  const v1::SolveRequest request = TestSolveRequest(5);
  grpc::ClientContext again;
  again.set_deadline(DeadlineIn(seconds(10)));
  ASSERT_TRUE(stub->Solve(&again, request, &response).ok());
  EXPECT_EQ(ikd.Stop(SIGTERM), 0);
}

}  // namespace
}  // namespace ik
