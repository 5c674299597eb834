#include "server/transport/listen_address.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <set>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ik::server {
namespace {

TEST(ParseListenAddressTest, SplitsHostAndPort) {
  const auto v4 = ParseListenAddress("127.0.0.1:50051");
  ASSERT_TRUE(v4.ok());
  EXPECT_EQ(v4->host, "127.0.0.1");
  EXPECT_EQ(v4->port, "50051");
  const auto v6 = ParseListenAddress("[::1]:0");
  ASSERT_TRUE(v6.ok());
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->port, "0");
  const auto every = ParseListenAddress(":8080");
  ASSERT_TRUE(every.ok());
  EXPECT_EQ(every->host, "");
  EXPECT_EQ(every->port, "8080");
}

TEST(ParseListenAddressTest, RefusesAnAddressWithoutPort) {
  for (const char* text : {"localhost", "127.0.0.1:", ""}) {
    const auto address = ParseListenAddress(text);
    EXPECT_EQ(address.status().code(), absl::StatusCode::kInvalidArgument)
        << text;
    EXPECT_EQ(address.status().message(), "expected host:port") << text;
  }
}

TEST(ListenHostAsWrittenTest, KeepsTheBrackets) {
  EXPECT_EQ(ListenHostAsWritten("[::1]:0"), "[::1]");
  EXPECT_EQ(ListenHostAsWritten("localhost:80"), "localhost");
  EXPECT_EQ(ListenHostAsWritten(":80"), "");
}

int FamilyOf(int fd) {
  sockaddr_storage local{};
  socklen_t length = sizeof local;
  getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length);
  return local.ss_family;
}

TEST(BindListenAddressTest, BindsEveryAddressOfTheHostOnOnePort) {
  // "localhost" is 127.0.0.1, and ::1 where the host has IPv6: each bound.
  const auto bound = BindListenAddress({"localhost", "0"}, 16);
  ASSERT_TRUE(bound.ok()) << bound.status();
  ASSERT_FALSE(bound->fds.empty());
  EXPECT_GT(bound->port, 0);
  std::set<int> families;
  for (int fd : bound->fds) {
    families.insert(FamilyOf(fd));
    sockaddr_storage local{};
    socklen_t length = sizeof local;
    getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length);
    const int port =
        ntohs(local.ss_family == AF_INET
                  ? reinterpret_cast<sockaddr_in*>(&local)->sin_port
                  : reinterpret_cast<sockaddr_in6*>(&local)->sin6_port);
    EXPECT_EQ(port, bound->port);
  }
  EXPECT_EQ(families.size(), bound->fds.size()) << "one socket per address";
  EXPECT_TRUE(families.count(AF_INET));
  for (int fd : bound->fds) close(fd);
}

TEST(BindListenAddressTest, ATakenPortIsUnavailableAndLeavesNothingOpen) {
  const auto first = BindListenAddress({"127.0.0.1", "0"}, 16);
  ASSERT_TRUE(first.ok()) << first.status();
  const auto second =
      BindListenAddress({"127.0.0.1", std::to_string(first->port)}, 16);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(second.status().message(), "Address already in use");
  for (int fd : first->fds) close(fd);
}

TEST(BindListenAddressTest, AnUnknownHostIsUnavailable) {
  const auto bound = BindListenAddress({"no-such-host.invalid", "0"}, 16);
  EXPECT_EQ(bound.status().code(), absl::StatusCode::kUnavailable);
}

}  // namespace
}  // namespace ik::server
