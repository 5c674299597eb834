// /metrics of a live ikd: counters move by exactly the calls made, planar
// ("solve", "solve_batch", "solve_stream") and spatial ("solve3", ...) each
// under their own method labels, in-flight gauges are back at zero, and the
// exposition passes `promtool check metrics`.
#include <cmath>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "tests/process_util.h"

namespace ik {
namespace {

constexpr char kPromtool[] = "/usr/bin/promtool";

std::map<std::string, double> Scrape(const std::string& address) {
  int status = 0;
  testing::Samples samples = testing::ScrapeMetrics(address, &status);
  EXPECT_EQ(status, 200);
  return samples;
}

// Each sample of `expected` (sample -> how much it moved) moved by exactly
// that much from `before` to `after`, and is exposed.
void ExpectDeltas(const testing::Samples& before, const testing::Samples& after,
                  const std::vector<std::pair<std::string, double>>& expected) {
  for (const auto& [key, delta] : expected) {
    EXPECT_TRUE(after.count(key)) << key;
    EXPECT_EQ(
        testing::SampleValue(after, key) - testing::SampleValue(before, key),
        delta)
        << key;
  }
}

// The in-flight gauge of each of `methods` is exposed and back at zero.
void ExpectNoneInFlight(const testing::Samples& after,
                        const std::vector<std::string>& methods) {
  for (const std::string& method : methods) {
    const std::string key = R"(ik_rpc_in_flight{method=")" + method + "\"}";
    EXPECT_TRUE(after.count(key)) << key;
    EXPECT_EQ(testing::SampleValue(after, key), 0) << key;
  }
}

class MetricsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ikd_.ok()) << ikd_.stderr_text();
    ASSERT_FALSE(ikd_.metrics_address().empty());
    stub_ = v1::IkService::NewStub(grpc::CreateChannel(
        ikd_.grpc_address(), grpc::InsecureChannelCredentials()));
  }

  static void SetDeadline(grpc::ClientContext* context) {
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::seconds(10));
  }

  grpc::Status Solve(double x, double y, double upper = 1) {
    v1::SolveRequest request;
    request.mutable_limb()->set_upper_length(upper);
    request.mutable_limb()->set_lower_length(1);
    request.mutable_target()->set_x(x);
    request.mutable_target()->set_y(y);
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::SolveResponse response;
    return stub_->Solve(&context, request, &response);
  }

  // Sends `request` twice over one new stream (`open` starts it on the
  // context it is given), reads both answers and closes the stream cleanly.
  template <typename Response, typename Request, typename Open>
  static void StreamTwice(const Request& request, Open open) {
    grpc::ClientContext context;
    SetDeadline(&context);
    auto stream = open(&context);
    Response response;
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(stream->Write(request));
      ASSERT_TRUE(stream->Read(&response));
    }
    stream->WritesDone();
    ASSERT_TRUE(stream->Finish().ok());
  }

  // A spatial request on a 1/1 limb at the origin, target on the z axis.
  static v1::Solve3Request Request3(double z, double upper = 1) {
    v1::Solve3Request request;
    request.mutable_limb()->set_upper_length(upper);
    request.mutable_limb()->set_lower_length(1);
    request.mutable_target()->set_z(z);
    request.mutable_pole()->set_y(1);
    return request;
  }

  testing::IkdProcess ikd_;
  std::unique_ptr<v1::IkService::Stub> stub_;
};

TEST_F(MetricsTest, CountersMoveByTheCallsMade) {
  const auto before = Scrape(ikd_.metrics_address());
  ASSERT_TRUE(Solve(1, 1).ok());       // reached
  ASSERT_TRUE(Solve(5, 0).ok());       // too far
  ASSERT_TRUE(Solve(0, 0).ok());       // at root
  ASSERT_FALSE(Solve(1, 1, -1).ok());  // invalid argument
  v1::SolveBatchRequest batch;
  batch.mutable_limb()->set_upper_length(1);
  batch.mutable_limb()->set_lower_length(1);
  for (double x : {0.5, 1.0, 1.5, 9.0, 2.0}) {
    batch.add_target_x(x);
    batch.add_target_y(0);
  }
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::SolveBatchResponse response;
    ASSERT_TRUE(stub_->SolveBatch(&context, batch, &response).ok());
  }
  v1::SolveRequest streamed;
  streamed.mutable_limb()->set_upper_length(1);
  streamed.mutable_limb()->set_lower_length(1);
  streamed.mutable_target()->set_x(1);
  StreamTwice<v1::SolveResponse>(streamed, [this](grpc::ClientContext* c) {
    return stub_->SolveStream(c);
  });
  const auto after = Scrape(ikd_.metrics_address());
  // Solve: reached, too_far, target_at_root. Batch (1,1 limb): 0.5 and 1.0
  // and 1.5 reached, 9 too far, 2 singular. Stream: 2 x reached.
  ExpectDeltas(
      before, after,
      {
          {R"(ik_rpc_requests_total{code="ok",method="solve"})", 3},
          {R"(ik_rpc_requests_total{code="invalid_argument",method="solve"})",
           1},
          {R"(ik_rpc_requests_total{code="ok",method="solve_batch"})", 1},
          {R"(ik_rpc_requests_total{code="ok",method="solve_stream"})", 1},
          {R"(ik_rpc_duration_seconds_count{method="solve"})", 4},
          {R"(ik_rpc_duration_seconds_count{method="solve_batch"})", 1},
          {R"(ik_solves_total{outcome="reached"})", 1 + 3 + 2},
          {R"(ik_solves_total{outcome="too_far"})", 1 + 1},
          {R"(ik_solves_total{outcome="target_at_root"})", 1},
          {R"(ik_solves_total{outcome="reached_singular"})", 1},
          {R"(ik_solves_total{outcome="too_close"})", 0},
          {"ik_batch_targets_count", 1},
          {"ik_batch_targets_sum", 5},
          {R"(ik_batch_targets_bucket{le="10"})", 1},
          {R"(ik_batch_targets_bucket{le="1"})", 0},
      });
  ExpectNoneInFlight(after, {"solve", "solve_batch", "solve_stream"});
  // Duration buckets span 10 us to 1 s.
  EXPECT_TRUE(after.count(
      R"(ik_rpc_duration_seconds_bucket{method="solve",le="1e-05"})"));
  EXPECT_TRUE(
      after.count(R"(ik_rpc_duration_seconds_bucket{method="solve",le="1"})"));
}

TEST_F(MetricsTest, Solve3MethodsAreCountedUnderTheirOwnLabels) {
  const auto before = Scrape(ikd_.metrics_address());
  for (const auto& request : {Request3(1), Request3(5), Request3(1, -1)}) {
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::Solve3Response response;
    stub_->Solve3(&context, request, &response);
  }
  {
    v1::Solve3BatchRequest batch;
    batch.mutable_limb()->set_upper_length(1);
    batch.mutable_limb()->set_lower_length(1);
    for (double z : {0.0, 1.0, 2.0}) {  // at root, reached, singular
      batch.add_target_x(0);
      batch.add_target_y(0);
      batch.add_target_z(z);
    }
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::Solve3BatchResponse response;
    ASSERT_TRUE(stub_->Solve3Batch(&context, batch, &response).ok());
  }
  StreamTwice<v1::Solve3Response>(Request3(1), [this](grpc::ClientContext* c) {
    return stub_->Solve3Stream(c);
  });
  const auto after = Scrape(ikd_.metrics_address());
  // Solve3: reached, too far, invalid. Batch: at root, reached, singular.
  // Stream: 2 x reached.
  ExpectDeltas(
      before, after,
      {
          {R"(ik_rpc_requests_total{code="ok",method="solve3"})", 2},
          {R"(ik_rpc_requests_total{code="invalid_argument",method="solve3"})",
           1},
          {R"(ik_rpc_requests_total{code="ok",method="solve3_batch"})", 1},
          {R"(ik_rpc_requests_total{code="ok",method="solve3_stream"})", 1},
          {R"(ik_rpc_duration_seconds_count{method="solve3"})", 3},
          {R"(ik_solves_total{outcome="reached"})", 1 + 1 + 2},
          {R"(ik_solves_total{outcome="too_far"})", 1},
          {R"(ik_solves_total{outcome="target_at_root"})", 1},
          {R"(ik_solves_total{outcome="reached_singular"})", 1},
          {"ik_batch_targets_count", 1},
          {"ik_batch_targets_sum", 3},
      });
  ExpectNoneInFlight(after, {"solve3", "solve3_batch", "solve3_stream"});
}

TEST_F(MetricsTest, PromtoolFindsNothingToLint) {
  ASSERT_TRUE(Solve(1, 1).ok());
  int status = 0;
  const std::string body =
      testing::HttpGet(ikd_.metrics_address(), "/metrics", &status);
  ASSERT_EQ(status, 200);
  const auto result =
      testing::RunProcess({kPromtool, "check", "metrics"}, body);
  EXPECT_EQ(result.exit_code, 0) << result.stdout_text << result.stderr_text;
  EXPECT_EQ(result.stdout_text + result.stderr_text, "");
  // The check can fail: a counter without _total is flagged.
  const auto bad = testing::RunProcess(
      {kPromtool, "check", "metrics"},
      "# HELP bad_counter x\n# TYPE bad_counter counter\nbad_counter 1\n");
  EXPECT_NE(bad.stdout_text + bad.stderr_text, "");
}

TEST_F(MetricsTest, NoRequestDataInMetrics) {
  ASSERT_TRUE(Solve(123.456789, 987.654321).ok());
  const std::string body = testing::HttpGet(ikd_.metrics_address(), "/metrics");
  EXPECT_EQ(body.find("123.456789"), std::string::npos);
  EXPECT_EQ(body.find("987.654321"), std::string::npos);
}

}  // namespace
}  // namespace ik
