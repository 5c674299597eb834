// Slow, stalled and non-reading clients against a real ikd process on
// loopback: with hundreds of connections held half-open on the HTTP
// gateway, /metrics and gRPC ports, each port still answers a normal
// request within 1 s; the HTTP deadlines (absolute, not reset by trickled
// bytes) close the stalled connections with their reason counted; the
// connection caps answer 503 with Connection: close; ikd's file descriptors
// stay within what the caps allow. Attackers bind 127.0.0.2 and up so that
// per-address caps never refuse the probe from 127.0.0.1. Each test is a
// row of docs/reliability.md. The same binary runs against the container
// image as container.slow_clients (IK_IKD_IMAGE, tests/process_util.h).
#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/hardening_util.h"
#include "tests/process_util.h"

namespace ik {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

// Stalled connections per port.
constexpr int kAttackers = 200;
// Spread over this many source addresses (127.0.0.2 ...).
constexpr int kAttackerAddresses = 10;
// The short deadlines the tests run ikd with, in seconds.
constexpr int kDeadlineSeconds = 2;
// How soon a normal request must be answered while the attack is held.
constexpr milliseconds kProbeBound{1000};
// Slack for a deadline to fire and the close to be seen, beyond the deadline.
constexpr milliseconds kCloseSlack{3000};

std::vector<std::string> ShortDeadlineFlags() {
  std::vector<std::string> flags;
  for (const char* port : {"http", "metrics"}) {
    for (const char* name : {"header-timeout-seconds", "body-timeout-seconds",
                             "idle-timeout-seconds", "write-timeout-seconds"}) {
      flags.push_back(std::string("--") + port + "-" + name);
      flags.push_back(std::to_string(kDeadlineSeconds));
    }
  }
  return flags;
}

std::vector<std::string> Concat(std::vector<std::string> a,
                                const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// A socket from `source` ("127.0.0.2") connected to `address` ("host:port"),
// -1 on failure. Non-blocking after the connect.
int ConnectFrom(const std::string& source, const std::string& address) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in local{};
  local.sin_family = AF_INET;
  inet_pton(AF_INET, source.c_str(), &local.sin_addr);
  const std::size_t colon = address.rfind(':');
  sockaddr_in remote{};
  remote.sin_family = AF_INET;
  remote.sin_port =
      htons(static_cast<uint16_t>(std::stoi(address.substr(colon + 1))));
  inet_pton(AF_INET, address.substr(0, colon).c_str(), &remote.sin_addr);
  if (bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0 ||
      connect(fd, reinterpret_cast<sockaddr*>(&remote), sizeof remote) != 0) {
    close(fd);
    return -1;
  }
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

std::string AttackerAddress(int i) {
  return "127.0.0." + std::to_string(2 + i % kAttackerAddresses);
}

void SendAll(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n =
        send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;
    sent += static_cast<std::size_t>(n);
  }
}

// Reads what is there without waiting; true when the peer has closed (EOF
// or reset).
bool PeerClosed(int fd) {
  char buffer[4096];
  while (true) {
    const ssize_t n = recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n == 0) return true;
    if (n < 0) return errno != EAGAIN && errno != EWOULDBLOCK;
  }
}

// Open connections that each sent `partial` and nothing more.
class StalledConnections {
 public:
  StalledConnections(const std::string& address, const std::string& partial,
                     int count) {
    for (int i = 0; i < count; ++i) {
      const int fd = ConnectFrom(AttackerAddress(i), address);
      if (fd < 0) continue;
      SendAll(fd, partial);
      fds_.push_back(fd);
    }
  }
  ~StalledConnections() {
    for (int fd : fds_) close(fd);
  }
  std::size_t size() const { return fds_.size(); }
  // Connections the server has closed.
  int Closed() const {
    int closed = 0;
    for (int fd : fds_) closed += PeerClosed(fd) ? 1 : 0;
    return closed;
  }
  const std::vector<int>& fds() const { return fds_; }

 private:
  std::vector<int> fds_;
};

// Open file descriptors of `pid`.
int OpenFds(pid_t pid) {
  DIR* dir = opendir(("/proc/" + std::to_string(pid) + "/fd").c_str());
  if (dir == nullptr) return -1;
  int count = 0;
  while (readdir(dir) != nullptr) ++count;
  closedir(dir);
  return count - 2;  // . and ..
}

// gRPC health of ikd, on a connection of its own.
bool GrpcServing(const std::string& address) {
  auto stub = grpc::health::v1::Health::NewStub(testing::OwnChannel(address));
  grpc::ClientContext context;
  context.set_deadline(testing::DeadlineIn(kProbeBound));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  return stub->Check(&context, request, &response).ok() &&
         response.status() == grpc::health::v1::HealthCheckResponse::SERVING;
}

double ClosedTotal(const std::string& metrics_address, const char* frontend,
                   const char* reason) {
  return testing::SampleValue(
      testing::ScrapeMetrics(metrics_address),
      std::string("ik_connections_closed_total{frontend=\"") + frontend +
          "\",reason=\"" + reason + "\"}");
}

template <typename F>
milliseconds Timed(F f) {
  const auto start = Clock::now();
  f();
  return std::chrono::duration_cast<milliseconds>(Clock::now() - start);
}

TEST(SlowClientTest, EveryPortAnswersWhileHundredsOfConnectionsStall) {
  // Caps above the attack, so that the deadlines (not the caps) are what
  // frees the connections.
  testing::IkdProcess ikd(Concat(
      ShortDeadlineFlags(),
      {"--http-max-connections", "300", "--http-max-connections-per-client",
       "30", "--metrics-max-connections", "300",
       "--metrics-max-connections-per-client", "30"}));
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const int fds_before = OpenFds(ikd.pid());
  const auto attack_start = Clock::now();
  StalledConnections http(ikd.http_address(),
                          "GET /healthz HTTP/1.1\r\nHost: ikd\r\n", kAttackers);
  StalledConnections metrics(ikd.metrics_address(),
                             "GET /metrics HTTP/1.1\r\nHost: ikd\r\n",
                             kAttackers);
  StalledConnections grpc_port(ikd.grpc_address(), "PRI * HTTP/2.0\r\n",
                               kAttackers);
  ASSERT_EQ(http.size(), kAttackers);
  ASSERT_EQ(metrics.size(), kAttackers);
  ASSERT_EQ(grpc_port.size(), kAttackers);

  int status = 0;
  const milliseconds http_latency =
      Timed([&] { testing::HttpGet(ikd.http_address(), "/healthz", &status); });
  EXPECT_EQ(status, 200);
  const milliseconds solve_latency = Timed([&] {
    testing::HttpPost(ikd.http_address(), "/v1/solve",
                      R"({"limb":{"upperLength":1,"lowerLength":1},)"
                      R"("target":{"x":1,"y":1}})",
                      &status);
  });
  EXPECT_EQ(status, 200);
  const milliseconds metrics_latency = Timed(
      [&] { testing::HttpGet(ikd.metrics_address(), "/metrics", &status); });
  EXPECT_EQ(status, 200);
  bool serving = false;
  const milliseconds grpc_latency =
      Timed([&] { serving = GrpcServing(ikd.grpc_address()); });
  EXPECT_TRUE(serving);
  EXPECT_LT(http_latency, kProbeBound);
  EXPECT_LT(solve_latency, kProbeBound);
  EXPECT_LT(metrics_latency, kProbeBound);
  EXPECT_LT(grpc_latency, kProbeBound);
  std::printf(
      "with %d stalled connections on each port: /healthz %lld ms, "
      "/v1/solve %lld ms, /metrics %lld ms, gRPC health %lld ms\n",
      kAttackers, static_cast<long long>(http_latency.count()),
      static_cast<long long>(solve_latency.count()),
      static_cast<long long>(metrics_latency.count()),
      static_cast<long long>(grpc_latency.count()));

  // Within the caps: each HTTP port holds at most its cap (plus the
  // refusal slots); gRPC its stalled connections.
  const int fds_during = OpenFds(ikd.pid());
  EXPECT_LE(fds_during - fds_before, 300 + 300 + kAttackers + 2 * 16)
      << "before " << fds_before << ", during " << fds_during;

  // The header deadline closes every stalled HTTP and metrics connection.
  EXPECT_TRUE(testing::WaitUntil(
      [&] {
        return http.Closed() == kAttackers && metrics.Closed() == kAttackers;
      },
      seconds(kDeadlineSeconds) + kCloseSlack, milliseconds(100)))
      << http.Closed() << " http and " << metrics.Closed()
      << " metrics connections closed";
  EXPECT_GE(Clock::now() - attack_start,
            seconds(kDeadlineSeconds) - milliseconds(100));
  EXPECT_EQ(ClosedTotal(ikd.metrics_address(), "http", "header_timeout"),
            kAttackers);
  EXPECT_EQ(ClosedTotal(ikd.metrics_address(), "metrics", "header_timeout"),
            kAttackers);
  int fds_after = 0;
  EXPECT_TRUE(testing::WaitUntil(
      [&] {
        fds_after = OpenFds(ikd.pid());
        return fds_after <= fds_during - 2 * kAttackers + 8;
      },
      seconds(2)));
  std::printf("ikd's open descriptors: %d before, %d while held, %d after\n",
              fds_before, fds_during, fds_after);
}

TEST(SlowClientTest, TrickledHeadersAndBodiesAreCutAtTheirDeadlines) {
  testing::IkdProcess ikd(ShortDeadlineFlags());
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  // One byte of the head every 300 ms (an inactivity timeout would never
  // fire), and a body trickled the same way.
  const int header_fd = ConnectFrom("127.0.0.2", ikd.http_address());
  const int body_fd = ConnectFrom("127.0.0.3", ikd.http_address());
  ASSERT_GE(header_fd, 0);
  ASSERT_GE(body_fd, 0);
  SendAll(body_fd,
          "POST /v1/solve HTTP/1.1\r\nHost: ikd\r\nContent-Length: 1000\r\n"
          "\r\n{");
  const std::string head = "GET /healthz HTTP/1.1\r\nHost: ikd\r\nX-Slow: ";
  const auto start = Clock::now();
  bool header_closed = false;
  bool body_closed = false;
  milliseconds header_closed_after{0};
  milliseconds body_closed_after{0};
  for (std::size_t i = 0;
       Clock::now() - start < seconds(kDeadlineSeconds) + kCloseSlack &&
       !(header_closed && body_closed);
       ++i) {
    SendAll(header_fd, std::string(1, i < head.size() ? head[i] : 'a'));
    SendAll(body_fd, " ");
    std::this_thread::sleep_for(milliseconds(300));
    const auto elapsed =
        std::chrono::duration_cast<milliseconds>(Clock::now() - start);
    if (!header_closed && PeerClosed(header_fd)) {
      header_closed = true;
      header_closed_after = elapsed;
    }
    if (!body_closed && PeerClosed(body_fd)) {
      body_closed = true;
      body_closed_after = elapsed;
    }
  }
  EXPECT_TRUE(header_closed);
  EXPECT_TRUE(body_closed);
  EXPECT_GE(header_closed_after, seconds(kDeadlineSeconds));
  EXPECT_GE(body_closed_after, seconds(kDeadlineSeconds));
  close(header_fd);
  close(body_fd);
  EXPECT_EQ(ClosedTotal(ikd.metrics_address(), "http", "header_timeout"), 1);
  EXPECT_EQ(ClosedTotal(ikd.metrics_address(), "http", "body_timeout"), 1);
}

TEST(SlowClientTest, ClientsThatNeverReadAndIdleKeepAliveAreClosed) {
  testing::IkdProcess ikd(ShortDeadlineFlags());
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  // Pipelined requests for the playground's script, never read: the
  // answers fill the socket buffers and the write deadline closes it.
  const int reader_fd = ConnectFrom("127.0.0.2", ikd.http_address());
  ASSERT_GE(reader_fd, 0);
  int small = 4096;
  setsockopt(reader_fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  std::string pipelined;
  for (int i = 0; i < 2000; ++i) {
    pipelined += "GET /playground.js HTTP/1.1\r\nHost: ikd\r\n\r\n";
  }
  SendAll(reader_fd, pipelined);
  // A keep-alive connection that asks once and then waits.
  const int idle_fd = ConnectFrom("127.0.0.3", ikd.http_address());
  ASSERT_GE(idle_fd, 0);
  SendAll(idle_fd, "GET /healthz HTTP/1.1\r\nHost: ikd\r\n\r\n");
  const milliseconds bound = 2 * seconds(kDeadlineSeconds) + kCloseSlack;
  EXPECT_TRUE(testing::WaitUntil(
      [&] {
        return ClosedTotal(ikd.metrics_address(), "http", "write_timeout") ==
                   1 &&
               ClosedTotal(ikd.metrics_address(), "http", "idle_timeout") == 1;
      },
      bound, milliseconds(200)));
  EXPECT_TRUE(PeerClosed(idle_fd));
  close(reader_fd);
  close(idle_fd);
  int status = 0;
  testing::HttpGet(ikd.http_address(), "/healthz", &status);
  EXPECT_EQ(status, 200);
}

// A request head whose body never comes: the connection is busy with a
// request (in its body phase) until the body deadline.
constexpr char kStalledBody[] =
    "POST /v1/solve HTTP/1.1\r\nHost: ikd\r\nContent-Type: "
    "application/json\r\nContent-Length: 100\r\n\r\n";

TEST(SlowClientTest, OverTheCapsConnectionsGet503AndConnectionClose) {
  testing::IkdProcess ikd({"--http-max-connections", "20",
                           "--http-max-connections-per-client", "5",
                           "--metrics-max-connections", "4"});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  // Per client: five held from 127.0.0.2, the sixth is refused.
  std::vector<int> fds;
  for (int i = 0; i < 5; ++i) {
    fds.push_back(ConnectFrom("127.0.0.2", ikd.http_address()));
  }
  const auto over_cap_answer = [](int fd) {
    SendAll(fd, "GET /healthz HTTP/1.1\r\nHost: ikd\r\n\r\n");
    std::string answer;
    char buffer[4096];
    const auto give_up = Clock::now() + seconds(5);
    while (Clock::now() < give_up) {
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = read(fd, buffer, sizeof buffer);
      if (n <= 0) break;
      answer.append(buffer, static_cast<std::size_t>(n));
    }
    return answer;
  };
  const int sixth = ConnectFrom("127.0.0.2", ikd.http_address());
  ASSERT_GE(sixth, 0);
  const std::string refused = over_cap_answer(sixth);
  close(sixth);
  EXPECT_THAT(refused, ::testing::StartsWith("HTTP/1.1 503"));
  EXPECT_THAT(refused, ::testing::HasSubstr("Connection: close"));
  EXPECT_THAT(refused, ::testing::HasSubstr("too many connections"));
  // Another address is not affected.
  int status = 0;
  testing::HttpGet(ikd.http_address(), "/healthz", &status);
  EXPECT_EQ(status, 200);
  // Total: the five silent ones make room (see the next test), so fill the
  // cap with connections busy with a request (a body that never comes); then
  // 127.0.0.1 is refused.
  for (int fd : fds) close(fd);
  fds.clear();
  ASSERT_TRUE(testing::WaitUntil(
      [&] {
        return testing::SampleValue(
                   testing::ScrapeMetrics(ikd.metrics_address()),
                   R"(ik_connections{frontend="http"})") == 0;
      },
      seconds(5), milliseconds(50)));
  for (int i = 0; i < 20; ++i) {
    const int fd =
        ConnectFrom("127.0.0." + std::to_string(2 + i % 4), ikd.http_address());
    SendAll(fd, kStalledBody);
    fds.push_back(fd);
  }
  const int over_total = ConnectFrom("127.0.0.1", ikd.http_address());
  ASSERT_GE(over_total, 0);
  EXPECT_THAT(over_cap_answer(over_total),
              ::testing::StartsWith("HTTP/1.1 503"));
  close(over_total);
  // The metrics port has its own cap.
  std::vector<int> metrics_fds;
  for (int i = 0; i < 4; ++i) {
    metrics_fds.push_back(ConnectFrom("127.0.0.2", ikd.metrics_address()));
    SendAll(metrics_fds.back(), kStalledBody);
  }
  const int over_metrics = ConnectFrom("127.0.0.1", ikd.metrics_address());
  EXPECT_THAT(over_cap_answer(over_metrics),
              ::testing::StartsWith("HTTP/1.1 503"));
  close(over_metrics);
  for (int fd : metrics_fds) close(fd);
  for (int fd : fds) close(fd);
  // Counted by reason once the connections are gone.
  const auto counts = [&] {
    const testing::Samples samples =
        testing::ScrapeMetrics(ikd.metrics_address());
    const auto value = [&samples](const char* frontend, const char* name) {
      return testing::SampleValue(
          samples, std::string("ik_connections_closed_total{frontend=\"") +
                       frontend + "\",reason=\"" + name + "\"}");
    };
    // A scrape that comes before ikd has seen the metrics connections
    // close is refused too, so the metrics port counts at least one.
    return std::to_string(value("http", "max_connections_per_client")) + " " +
           std::to_string(value("http", "max_connections")) + " " +
           std::to_string(value("metrics", "max_connections") >= 1) + " " +
           std::to_string(testing::SampleValue(
               samples, R"(ik_connections{frontend="http"})"));
  };
  EXPECT_TRUE(testing::WaitUntil(
      [&] { return counts() == "1.000000 1.000000 1 0.000000"; }, seconds(5),
      milliseconds(100)))
      << "per client, total, metrics total, http open: " << counts();
}

TEST(SlowClientTest, AtTheTotalCapTheLongestWaitingConnectionMakesRoom) {
  constexpr int kCap = 20;
  testing::IkdProcess ikd({"--http-max-connections", std::to_string(kCap),
                           "--metrics-max-connections", std::to_string(kCap)});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::pair<std::string, std::string> ports[] = {
      {ikd.http_address(), "/healthz"}, {ikd.metrics_address(), "/metrics"}};
  for (const auto& [address, path] : ports) {
    SCOPED_TRACE(address + path);
    // Fill the cap with connections that never send a request, the first
    // one longest ago.
    StalledConnections silent(address, "", kCap);
    ASSERT_EQ(silent.size(), static_cast<std::size_t>(kCap));
    std::this_thread::sleep_for(milliseconds(200));
    ASSERT_EQ(silent.Closed(), 0);
    // A client with a request is served, in the room the oldest made.
    int status = 0;
    EXPECT_LT(Timed([&] { testing::HttpGet(address, path, &status); }),
              kProbeBound);
    EXPECT_EQ(status, 200);
    EXPECT_TRUE(testing::WaitUntil([&] { return PeerClosed(silent.fds()[0]); },
                                   seconds(2), milliseconds(20)));
    EXPECT_EQ(silent.Closed(), 1);
  }
  EXPECT_EQ(ClosedTotal(ikd.metrics_address(), "http", "max_connections"), 1);
  EXPECT_GE(ClosedTotal(ikd.metrics_address(), "metrics", "max_connections"),
            1);
}

TEST(SlowClientTest, LimitFlagsAreListedAndBadValuesAreStartupErrors) {
  const auto help = testing::RunProcess(testing::IkdCommand({"--help"}));
  for (const char* flag :
       {"--http-max-connections UINT=256", "--http-max-connections-per-client",
        "--http-header-timeout-seconds FLOAT:POSITIVE=10",
        "--http-body-timeout-seconds", "--http-idle-timeout-seconds",
        "--http-write-timeout-seconds", "--metrics-max-connections UINT=128",
        "--metrics-max-connections-per-client",
        "--metrics-header-timeout-seconds", "--metrics-body-timeout-seconds",
        "--metrics-idle-timeout-seconds", "--metrics-write-timeout-seconds"}) {
    EXPECT_THAT(help.stdout_text, ::testing::HasSubstr(flag));
  }
  for (const char* flag :
       {"--http-header-timeout-seconds", "--metrics-idle-timeout-seconds"}) {
    const auto bad = testing::RunProcess(
        testing::IkdCommand({"--listen", "127.0.0.1:0", flag, "0"}));
    EXPECT_NE(bad.exit_code, 0) << flag;
    EXPECT_THAT(bad.stderr_text, ::testing::HasSubstr(flag));
  }
}

}  // namespace
}  // namespace ik
