// What the HTTP/JSON gateway answers to bytes that are not a well-formed
// HTTP request (oversized headers, bad Content-Length, broken chunking,
// binary garbage, pathologically nested JSON), sent raw over a TCP socket to
// a real in-process ikd: the status code of each case, and the server still
// serving afterwards. Each case is a row of docs/reliability.md.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <ostream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/ikd_server.h"
#include "tests/process_util.h"

namespace ik::server {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// Longest a case may take to be answered: every case here is answered as
// soon as the server has read what was sent.
constexpr milliseconds kAnswerTimeout{5000};

// The status of the first answer to `bytes` sent on a new connection to
// `address` ("host:port"), 0 when the connection closed without one. Stops
// reading as soon as the answer's head and Content-Length body are in.
int ExchangeRaw(const std::string& address, const std::string& bytes) {
  const std::size_t colon = address.rfind(':');
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port =
      htons(static_cast<uint16_t>(std::atoi(address.c_str() + colon + 1)));
  inet_pton(AF_INET, address.substr(0, colon).c_str(), &addr.sin_addr);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return 0;
  }
  // The server may answer and close before reading everything (a 200 kB
  // header): a failed send is not an error here.
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n =
        send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string response;
  const auto give_up = Clock::now() + kAnswerTimeout;
  char buffer[65536];
  while (Clock::now() < give_up) {
    const std::size_t head_end = response.find("\r\n\r\n");
    if (head_end != std::string::npos) {
      testing::HttpResponse parsed;
      parsed.headers = response.substr(0, head_end + 2);
      const std::string length = testing::HeaderValue(parsed, "Content-Length");
      if (!length.empty() &&
          response.size() >= head_end + 4 + std::stoul(length)) {
        break;
      }
    }
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  close(fd);
  if (response.compare(0, 5, "HTTP/") != 0) return 0;
  return std::atoi(response.c_str() + response.find(' ') + 1);
}

// A small valid Solve body.
const std::string kSolveBody =
    R"({"limb":{"upperLength":104,"lowerLength":185},"target":{"x":100,"y":50}})";

std::string Post(const std::string& headers, const std::string& body) {
  return "POST /v1/solve HTTP/1.1\r\nHost: ikd\r\nConnection: close\r\n" +
         headers + "\r\n" + body;
}

std::string Repeat(const std::string& text, int times) {
  std::string out;
  out.reserve(text.size() * static_cast<std::size_t>(times));
  for (int i = 0; i < times; ++i) out += text;
  return out;
}

std::string ManyHeaders(int count) {
  std::string headers;
  for (int i = 0; i < count; ++i) {
    headers += "X-Header-" + std::to_string(i) + ": v\r\n";
  }
  return headers;
}

std::string BinaryGarbage() {
  std::string bytes;
  for (int round = 0; round < 4; ++round) {
    for (int c = 0; c < 256; ++c) bytes.push_back(static_cast<char>(c));
  }
  return bytes + "\r\n\r\n";
}

struct BadInputCase {
  std::string name;
  std::string bytes;
  int status;  // the HTTP status answered
};

// gtest prints the case by name, not as bytes.
void PrintTo(const BadInputCase& c, std::ostream* os) { *os << c.name; }

std::string CaseName(const ::testing::TestParamInfo<BadInputCase>& param_info) {
  return param_info.param.name;
}

class HttpBadInputTest : public ::testing::TestWithParam<BadInputCase> {
 protected:
  static void SetUpTestSuite() {
    ServerOptions options;
    options.listen = "127.0.0.1:0";
    options.metrics_listen = "";
    options.http_listen = "127.0.0.1:0";
    absl::StatusOr<std::unique_ptr<IkdServer>> started =
        IkdServer::Start(options);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
  }
  static void TearDownTestSuite() { server_.reset(); }

  static std::unique_ptr<IkdServer> server_;
};

std::unique_ptr<IkdServer> HttpBadInputTest::server_;

TEST_P(HttpBadInputTest, IsAnsweredWithItsStatusAndTheServerLives) {
  const BadInputCase& c = GetParam();
  const auto started = Clock::now();
  EXPECT_EQ(ExchangeRaw(server_->http_address(), c.bytes), c.status);
  EXPECT_LT(Clock::now() - started, kAnswerTimeout);
  int status = 0;
  EXPECT_EQ(testing::HttpGet(server_->http_address(), "/healthz", &status),
            "{\"status\":\"SERVING\"}\n");
  EXPECT_EQ(status, 200);
  // A well-formed call on a new connection is answered as ever.
  EXPECT_EQ(
      ExchangeRaw(
          server_->http_address(),
          Post("Content-Length: " + std::to_string(kSolveBody.size()) + "\r\n",
               kSolveBody)),
      200);
}

INSTANTIATE_TEST_SUITE_P(
    Bytes, HttpBadInputTest,
    ::testing::Values(
        BadInputCase{"header_200kb",
                     "GET /healthz HTTP/1.1\r\nHost: ikd\r\nX-Big: " +
                         std::string(200'000, 'a') + "\r\n\r\n",
                     400},
        BadInputCase{"two_thousand_headers",
                     "GET /healthz HTTP/1.1\r\nHost: ikd\r\n" +
                         ManyHeaders(2000) + "\r\n",
                     400},
        BadInputCase{"uri_100kb",
                     "GET /" + std::string(100'000, 'a') +
                         " HTTP/1.1\r\nHost: ikd\r\n\r\n",
                     400},
        // A Content-Length that is not one number of at most 64 bits is a
        // framing error, which RFC 9112 section 6.3 answers with 400 and a
        // closed connection (not 411, which means "no length at all").
        BadInputCase{"negative_content_length",
                     Post("Content-Length: -5\r\n", kSolveBody), 400},
        BadInputCase{"non_numeric_content_length",
                     Post("Content-Length: abc\r\n", kSolveBody), 400},
        BadInputCase{
            "huge_content_length",
            Post("Content-Length: 99999999999999999999999\r\n", kSolveBody),
            400},
        BadInputCase{"content_length_over_the_body_limit",
                     Post("Content-Length: 999999999999\r\n", kSolveBody), 413},
        BadInputCase{"duplicate_content_length",
                     Post("Content-Length: 3\r\nContent-Length: " +
                              std::to_string(kSolveBody.size()) + "\r\n",
                          kSolveBody),
                     400},
        BadInputCase{
            "broken_chunking",
            Post("Transfer-Encoding: chunked\r\n", "zz\r\nabc\r\n0\r\n\r\n"),
            400},
        BadInputCase{"binary_garbage", BinaryGarbage(), 400},
        BadInputCase{"nul_bytes_in_the_request_line",
                     std::string("\0\1\2\xff GET / \r\n\r\n", 15), 400},
        BadInputCase{"request_line_without_version", "GET /healthz\r\n\r\n",
                     400},
        BadInputCase{"unknown_http_version",
                     "GET /healthz HTTP/9.9\r\nHost: ikd\r\n\r\n", 505},
        BadInputCase{"header_without_colon",
                     "GET /healthz HTTP/1.1\r\nHost ikd\r\n\r\n", 400},
        BadInputCase{
            "json_100k_deep_array",
            Post("Content-Length: 100000\r\n", std::string(100'000, '[')), 400},
        BadInputCase{
            "json_62k_deep_object",
            Post("Content-Length: 500000\r\n", Repeat("{\"limb\":", 62'500)),
            400}),
    CaseName);

}  // namespace
}  // namespace ik::server
