// Server reflection on a live ikd: generic tools can discover the API.
#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "google/protobuf/descriptor.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/process_util.h"

namespace ik {
namespace {

namespace reflection = grpc::reflection::v1alpha;

class ReflectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(ikd_.ok()) << ikd_.stderr_text();
    stub_ = reflection::ServerReflection::NewStub(grpc::CreateChannel(
        ikd_.grpc_address(), grpc::InsecureChannelCredentials()));
  }

  // One request/response exchange on a fresh reflection stream.
  reflection::ServerReflectionResponse Ask(
      const reflection::ServerReflectionRequest& request) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::seconds(10));
    auto stream = stub_->ServerReflectionInfo(&context);
    reflection::ServerReflectionResponse response;
    EXPECT_TRUE(stream->Write(request));
    EXPECT_TRUE(stream->Read(&response));
    stream->WritesDone();
    EXPECT_TRUE(stream->Finish().ok());
    return response;
  }

  testing::IkdProcess ikd_;
  std::unique_ptr<reflection::ServerReflection::Stub> stub_;
};

TEST_F(ReflectionTest, ListsTheServices) {
  reflection::ServerReflectionRequest request;
  request.set_list_services("");
  const auto response = Ask(request);
  std::vector<std::string> names;
  for (const auto& service : response.list_services_response().service()) {
    names.push_back(service.name());
  }
  EXPECT_THAT(names, ::testing::Contains("ik.v1.IkService"));
  EXPECT_THAT(names, ::testing::Contains("grpc.health.v1.Health"));
}

TEST_F(ReflectionTest, DescribesIkServiceMethods) {
  reflection::ServerReflectionRequest request;
  request.set_file_containing_symbol("ik.v1.IkService");
  const auto response = Ask(request);
  ASSERT_GT(response.file_descriptor_response().file_descriptor_proto_size(),
            0);
  google::protobuf::FileDescriptorProto file;
  ASSERT_TRUE(file.ParseFromString(
      response.file_descriptor_response().file_descriptor_proto(0)));
  EXPECT_EQ(file.name(), "ik/v1/ik.proto");
  EXPECT_EQ(file.package(), "ik.v1");
  ASSERT_EQ(file.service_size(), 1);
  std::vector<std::string> methods;
  for (const auto& method : file.service(0).method()) {
    methods.push_back(method.name());
  }
  EXPECT_THAT(methods, ::testing::ElementsAre(
                           "Solve", "SolveBatch", "SolveStream", "Solve3",
                           "Solve3Batch", "Solve3Stream", "SolveJoints",
                           "SolveJointsBatch", "SolveJointsStream"));
  for (int streaming : {2, 5, 8}) {
    EXPECT_TRUE(file.service(0).method(streaming).client_streaming());
    EXPECT_TRUE(file.service(0).method(streaming).server_streaming());
  }
}

TEST_F(ReflectionTest, UnknownSymbolIsNotFound) {
  reflection::ServerReflectionRequest request;
  request.set_file_containing_symbol("no.such.Thing");
  const auto response = Ask(request);
  EXPECT_EQ(response.error_response().error_code(),
            static_cast<int>(grpc::StatusCode::NOT_FOUND));
}

}  // namespace
}  // namespace ik
