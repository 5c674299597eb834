#include "server/service/health_service.h"

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"

namespace ik::server {
namespace {

using grpc::health::v1::Health;
using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

constexpr char kService[] = "ik.v1.IkService";
constexpr char kShuttingDown[] =
    "ikd is shutting down; retry on another replica";

// The health service alone on a real gRPC server on an ephemeral loopback
// port, with a client stub.
class HealthServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port);
    builder.RegisterService(&health_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_NE(port, 0);
    stub_ = Health::NewStub(
        grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                            grpc::InsecureChannelCredentials()));
  }

  void TearDown() override {
    // As IkdServer does: open watches end before gRPC's shutdown.
    health_.EndWatches();
    server_->Shutdown(std::chrono::system_clock::now() +
                      std::chrono::seconds(5));
  }

  // A context with a 10 s deadline.
  static std::unique_ptr<grpc::ClientContext> Context() {
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::seconds(10));
    return context;
  }

  static HealthCheckRequest Request(const std::string& service) {
    HealthCheckRequest request;
    request.set_service(service);
    return request;
  }

  // Before server_: it must outlive the server's last call.
  HealthService health_{{"", kService}};
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<Health::Stub> stub_;
};

TEST_F(HealthServiceTest, CheckAnswersKnownServicesAndRefusesOthers) {
  for (const char* service : {"", kService}) {
    HealthCheckResponse response;
    ASSERT_TRUE(
        stub_->Check(Context().get(), Request(service), &response).ok());
    EXPECT_EQ(response.status(), HealthCheckResponse::SERVING) << service;
  }
  HealthCheckResponse response;
  const grpc::Status unknown =
      stub_->Check(Context().get(), Request("no.such.Service"), &response);
  EXPECT_EQ(unknown.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(unknown.error_message(), "service name unknown");
}

TEST_F(HealthServiceTest, CheckFollowsSetServing) {
  health_.SetServing(false);
  HealthCheckResponse response;
  ASSERT_TRUE(stub_->Check(Context().get(), Request(kService), &response).ok());
  EXPECT_EQ(response.status(), HealthCheckResponse::NOT_SERVING);
  health_.SetServing(true);
  ASSERT_TRUE(stub_->Check(Context().get(), Request(kService), &response).ok());
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVING);
}

TEST_F(HealthServiceTest, WatchSeesEveryChangeAndEndsAfterTheLastOne) {
  auto context = Context();
  auto watch = stub_->Watch(context.get(), Request(kService));
  HealthCheckResponse status;
  ASSERT_TRUE(watch->Read(&status));
  EXPECT_EQ(status.status(), HealthCheckResponse::SERVING);
  health_.SetServing(false);
  ASSERT_TRUE(watch->Read(&status));
  EXPECT_EQ(status.status(), HealthCheckResponse::NOT_SERVING);
  health_.SetServing(true);
  ASSERT_TRUE(watch->Read(&status));
  EXPECT_EQ(status.status(), HealthCheckResponse::SERVING);
  // A drain: NOT_SERVING is written before the stream ends.
  health_.SetServing(false);
  health_.EndWatches();
  ASSERT_TRUE(watch->Read(&status));
  EXPECT_EQ(status.status(), HealthCheckResponse::NOT_SERVING);
  EXPECT_FALSE(watch->Read(&status));
  const grpc::Status end = watch->Finish();
  EXPECT_EQ(end.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(end.error_message(), kShuttingDown);
}

TEST_F(HealthServiceTest, WatchOfAnUnknownServiceSaysSo) {
  auto context = Context();
  auto watch = stub_->Watch(context.get(), Request("no.such.Service"));
  HealthCheckResponse status;
  ASSERT_TRUE(watch->Read(&status));
  EXPECT_EQ(status.status(), HealthCheckResponse::SERVICE_UNKNOWN);
}

TEST_F(HealthServiceTest, WatchOpenedAfterTheDrainGetsItsStatusThenEnds) {
  health_.SetServing(false);
  health_.EndWatches();
  auto context = Context();
  auto watch = stub_->Watch(context.get(), Request(kService));
  HealthCheckResponse status;
  ASSERT_TRUE(watch->Read(&status));
  EXPECT_EQ(status.status(), HealthCheckResponse::NOT_SERVING);
  EXPECT_FALSE(watch->Read(&status));
  EXPECT_EQ(watch->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST_F(HealthServiceTest, WatchCancelledByItsClientIsForgotten) {
  for (int i = 0; i < 3; ++i) {
    auto context = Context();
    auto watch = stub_->Watch(context.get(), Request(kService));
    HealthCheckResponse status;
    ASSERT_TRUE(watch->Read(&status));
    context->TryCancel();
    while (watch->Read(&status)) {
    }
    EXPECT_EQ(watch->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  // The cancelled watches are gone: telling and ending the remaining ones
  // touches none of them (ASan would see a use after free), and a new watch
  // still works.
  health_.SetServing(false);
  auto context = Context();
  auto watch = stub_->Watch(context.get(), Request(kService));
  HealthCheckResponse status;
  ASSERT_TRUE(watch->Read(&status));
  EXPECT_EQ(status.status(), HealthCheckResponse::NOT_SERVING);
  health_.EndWatches();
  EXPECT_FALSE(watch->Read(&status));
  EXPECT_EQ(watch->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
}

}  // namespace
}  // namespace ik::server
