#include "server/transport/connection_limiter.h"

#include <string>

#include "gtest/gtest.h"
#include "prometheus/registry.h"
#include "prometheus/text_serializer.h"

namespace ik::server {
namespace {

using Admission = ConnectionLimiter::Admission;

std::string Scrape(prometheus::Registry& registry) {
  return prometheus::TextSerializer().Serialize(registry.Collect());
}

TEST(ConnectionLimiterTest, NoCapsAdmitsEveryone) {
  ConnectionLimiter limiter(Frontend::kGrpc, {}, nullptr);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(limiter.TryAdmit("127.0.0.2"), Admission::kAdmitted);
  }
  EXPECT_EQ(limiter.open_connections(), 1000u);
  EXPECT_EQ(limiter.open_connections("127.0.0.2"), 1000u);
}

TEST(ConnectionLimiterTest, PerClientCapRefusesOnlyThatClient) {
  ConnectionLimiter limiter(
      Frontend::kHttp, {.max_connections = 10, .max_connections_per_client = 2},
      nullptr);
  EXPECT_EQ(limiter.TryAdmit("127.0.0.2"), Admission::kAdmitted);
  EXPECT_EQ(limiter.TryAdmit("127.0.0.2"), Admission::kAdmitted);
  EXPECT_EQ(limiter.TryAdmit("127.0.0.2"), Admission::kOverPerClient);
  EXPECT_EQ(limiter.TryAdmit("127.0.0.1"), Admission::kAdmitted);
  EXPECT_EQ(limiter.open_connections("127.0.0.2"), 2u);
  EXPECT_EQ(limiter.open_connections(), 3u);
  limiter.Release("127.0.0.2");
  EXPECT_EQ(limiter.TryAdmit("127.0.0.2"), Admission::kAdmitted);
}

TEST(ConnectionLimiterTest, TotalCapRefusesEveryNewClient) {
  ConnectionLimiter limiter(Frontend::kMetrics, {.max_connections = 2},
                            nullptr);
  EXPECT_EQ(limiter.TryAdmit("::1"), Admission::kAdmitted);
  EXPECT_EQ(limiter.TryAdmit("127.0.0.3"), Admission::kAdmitted);
  EXPECT_EQ(limiter.TryAdmit("127.0.0.4"), Admission::kOverTotal);
  EXPECT_EQ(limiter.open_connections("127.0.0.4"), 0u);
  limiter.Release("::1");
  EXPECT_EQ(limiter.TryAdmit("127.0.0.4"), Admission::kAdmitted);
}

TEST(ConnectionLimiterTest, ReleaseOfAnUnknownClientChangesNothing) {
  ConnectionLimiter limiter(Frontend::kGrpc, {.max_connections = 1}, nullptr);
  ASSERT_EQ(limiter.TryAdmit("127.0.0.2"), Admission::kAdmitted);
  limiter.Release("127.0.0.9");
  EXPECT_EQ(limiter.open_connections(), 1u);
  EXPECT_EQ(limiter.TryAdmit("127.0.0.3"), Admission::kOverTotal);
}

TEST(ConnectionLimiterTest, MetricsFollowAdmissionsAndRefusals) {
  prometheus::Registry registry;
  ConnectionMetrics metrics(registry);
  ConnectionLimiter limiter(
      Frontend::kGrpc, {.max_connections = 3, .max_connections_per_client = 1},
      &metrics);
  limiter.TryAdmit("127.0.0.2");
  limiter.TryAdmit("127.0.0.2");  // per-client refusal
  limiter.TryAdmit("127.0.0.3");
  limiter.TryAdmit("127.0.0.4");
  limiter.TryAdmit("127.0.0.5");  // total refusal
  limiter.Release("127.0.0.3");
  metrics.RecordClosed(Frontend::kHttp, CloseReason::kHeaderTimeout);
  const std::string text = Scrape(registry);
  EXPECT_NE(text.find("ik_connections{frontend=\"grpc\"} 2"), std::string::npos)
      << text;
  EXPECT_NE(text.find("ik_connections{frontend=\"http\"} 0"),
            std::string::npos);
  EXPECT_NE(text.find("ik_connections_closed_total{frontend=\"grpc\","
                      "reason=\"max_connections_per_client\"} 1"),
            std::string::npos);
  EXPECT_NE(text.find("ik_connections_closed_total{frontend=\"grpc\","
                      "reason=\"max_connections\"} 1"),
            std::string::npos);
  EXPECT_NE(text.find("ik_connections_closed_total{frontend=\"http\","
                      "reason=\"header_timeout\"} 1"),
            std::string::npos);
}

TEST(ConnectionLimiterTest, LabelsAreDistinct) {
  EXPECT_EQ(FrontendLabel(Frontend::kGrpc), "grpc");
  EXPECT_EQ(FrontendLabel(Frontend::kHttp), "http");
  EXPECT_EQ(FrontendLabel(Frontend::kMetrics), "metrics");
  EXPECT_EQ(CloseReasonLabel(CloseReason::kMaxConnectionsPerClient),
            "max_connections_per_client");
  EXPECT_EQ(CloseReasonLabel(CloseReason::kHandshakeTimeout),
            "handshake_timeout");
}

}  // namespace
}  // namespace ik::server
