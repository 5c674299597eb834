// The spatial methods' metrics on a live ikd process: requests by method
// ("solve3", "solve3_batch", "solve3_stream") and code, outcomes, batch
// sizes, in-flight gauges back at zero.
#include <chrono>
#include <memory>
#include <string>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "tests/process_util.h"

namespace ik {
namespace {

void SetDeadline(grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::seconds(10));
}

v1::Solve3Request Request(double z, double upper = 1) {
  v1::Solve3Request request;
  request.mutable_limb()->set_upper_length(upper);
  request.mutable_limb()->set_lower_length(1);
  request.mutable_target()->set_z(z);
  request.mutable_pole()->set_y(1);
  return request;
}

TEST(Metrics3dTest, Solve3MethodsAreCountedUnderTheirOwnLabels) {
  testing::IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const auto stub = v1::IkService::NewStub(grpc::CreateChannel(
      ikd.grpc_address(), grpc::InsecureChannelCredentials()));
  const testing::Samples before = testing::ScrapeMetrics(ikd.metrics_address());
  ASSERT_FALSE(before.empty());
  for (const auto& request : {Request(1), Request(5), Request(1, -1)}) {
    grpc::ClientContext context;
    SetDeadline(&context);
    v1::Solve3Response response;
    stub->Solve3(&context, request, &response);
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
    ASSERT_TRUE(stub->Solve3Batch(&context, batch, &response).ok());
  }
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    auto stream = stub->Solve3Stream(&context);
    v1::Solve3Response response;
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(stream->Write(Request(1)));
      ASSERT_TRUE(stream->Read(&response));
    }
    stream->WritesDone();
    ASSERT_TRUE(stream->Finish().ok());
  }
  const testing::Samples after = testing::ScrapeMetrics(ikd.metrics_address());
  const auto delta = [&](const std::string& key) {
    EXPECT_TRUE(after.count(key)) << key;
    return testing::SampleValue(after, key) - testing::SampleValue(before, key);
  };
  EXPECT_EQ(delta(R"(ik_rpc_requests_total{code="ok",method="solve3"})"), 2);
  EXPECT_EQ(
      delta(
          R"(ik_rpc_requests_total{code="invalid_argument",method="solve3"})"),
      1);
  EXPECT_EQ(delta(R"(ik_rpc_requests_total{code="ok",method="solve3_batch"})"),
            1);
  EXPECT_EQ(delta(R"(ik_rpc_requests_total{code="ok",method="solve3_stream"})"),
            1);
  EXPECT_EQ(delta(R"(ik_rpc_duration_seconds_count{method="solve3"})"), 3);
  // Solve3: reached, too far. Batch: at root, reached, singular. Stream: 2.
  EXPECT_EQ(delta(R"(ik_solves_total{outcome="reached"})"), 1 + 1 + 2);
  EXPECT_EQ(delta(R"(ik_solves_total{outcome="too_far"})"), 1);
  EXPECT_EQ(delta(R"(ik_solves_total{outcome="target_at_root"})"), 1);
  EXPECT_EQ(delta(R"(ik_solves_total{outcome="reached_singular"})"), 1);
  EXPECT_EQ(delta("ik_batch_targets_count"), 1);
  EXPECT_EQ(delta("ik_batch_targets_sum"), 3);
  for (const char* method : {"solve3", "solve3_batch", "solve3_stream"}) {
    const std::string key =
        std::string(R"(ik_rpc_in_flight{method=")") + method + "\"}";
    EXPECT_TRUE(after.count(key)) << key;
    EXPECT_EQ(testing::SampleValue(after, key), 0) << key;
  }
}

}  // namespace
}  // namespace ik
