// A test fixture: ikd's server (IkdServer) in process on an ephemeral
// loopback port, with a client channel and stub, for the service tests.
#ifndef IK_TESTS_IN_PROCESS_SERVICE_H_
#define IK_TESTS_IN_PROCESS_SERVICE_H_

#include <chrono>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "google/protobuf/message.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/ikd_server.h"
#include "tests/bad_input_cases.h"

namespace ik::testing {

class InProcessServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { StartServer({}); }

  // (Re)starts the server with `options`, listening on 127.0.0.1:0, with
  // metrics on another ephemeral port when `metrics` (else none); the HTTP
  // gateway as options.http_listen says (off unless set).
  void StartServer(server::ServerOptions options, bool metrics = false) {
    options.listen = "127.0.0.1:0";
    options.metrics_listen = metrics ? "127.0.0.1:0" : "";
    options.grace_period_seconds = grace_period_seconds_;
    server_.reset();
    absl::StatusOr<std::unique_ptr<server::IkdServer>> started =
        server::IkdServer::Start(options);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = *std::move(started);
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(-1);
    channel_ = grpc::CreateCustomChannel(
        server_->grpc_address(), grpc::InsecureChannelCredentials(), args);
    stub_ = v1::IkService::NewStub(channel_);
  }

  // A context with a 30 s deadline.
  static std::unique_ptr<grpc::ClientContext> Context() {
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::seconds(30));
    return context;
  }

  // Unary calls on stub_, each with a fresh Context().
  grpc::Status Solve(const v1::SolveRequest& request,
                     v1::SolveResponse* response) {
    return stub_->Solve(Context().get(), request, response);
  }
  grpc::Status SolveBatch(const v1::SolveBatchRequest& request,
                          v1::SolveBatchResponse* response) {
    return stub_->SolveBatch(Context().get(), request, response);
  }
  grpc::Status Solve3(const v1::Solve3Request& request,
                      v1::Solve3Response* response) {
    return stub_->Solve3(Context().get(), request, response);
  }
  grpc::Status SolveJoints(const v1::SolveJointsRequest& request,
                           v1::SolveJointsResponse* response) {
    return stub_->SolveJoints(Context().get(), request, response);
  }
  grpc::Status SolveJointsBatch(const v1::SolveJointsBatchRequest& request,
                                v1::SolveJointsBatchResponse* response) {
    return stub_->SolveJointsBatch(Context().get(), request, response);
  }

  // A unary method of the stub, e.g. &v1::IkService::Stub::Solve.
  template <typename Request, typename Response>
  using UnaryMethod = grpc::Status (v1::IkService::Stub::*)(
      grpc::ClientContext*, const Request&, Response*);

  // Sends each row of a bad-input table (tests/bad_input_cases.h) through
  // `method`: INVALID_ARGUMENT with exactly the row's message. Returns each
  // row's status, in the table's order (for transports that compare).
  template <typename Request, typename Response>
  std::vector<grpc::Status> ExpectBadInputRows(
      const std::vector<BadInputCase<Request>>& cases,
      UnaryMethod<Request, Response> method) {
    std::vector<grpc::Status> statuses;
    for (const BadInputCase<Request>& c : cases) {
      SCOPED_TRACE(c.name);
      Response response;
      statuses.push_back(
          (stub_.get()->*method)(Context().get(), c.request, &response));
      EXPECT_EQ(statuses.back().error_code(),
                grpc::StatusCode::INVALID_ARGUMENT);
      EXPECT_EQ(statuses.back().error_message(), c.message);
    }
    return statuses;
  }

  // Short, so that a test's open streams do not hold up its teardown; a test
  // of draining sets more before it starts a server.
  double grace_period_seconds_ = 1;
  std::unique_ptr<server::IkdServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::IkService::Stub> stub_;
};

// Checks a batch answer `part` to a request with answer_fields against the
// `full` answer to the same request without them: the outcome array and
// every array named in `asked` (field names of the response message) are
// equal to full's, bit for bit; every other array is empty.
inline void ExpectOnlyAskedArrays(const google::protobuf::Message& full,
                                  const google::protobuf::Message& part,
                                  std::set<std::string> asked) {
  asked.insert("outcome");
  const google::protobuf::Descriptor* descriptor = full.GetDescriptor();
  const google::protobuf::Reflection* reflection = full.GetReflection();
  for (int f = 0; f < descriptor->field_count(); ++f) {
    const google::protobuf::FieldDescriptor* field = descriptor->field(f);
    const int full_size = reflection->FieldSize(full, field);
    const int part_size = reflection->FieldSize(part, field);
    if (!asked.contains(field->name())) {
      EXPECT_EQ(part_size, 0) << field->name() << " was not asked for";
      continue;
    }
    ASSERT_EQ(part_size, full_size) << field->name();
    for (int i = 0; i < full_size; ++i) {
      if (field->cpp_type() ==
          google::protobuf::FieldDescriptor::CPPTYPE_ENUM) {
        ASSERT_EQ(reflection->GetRepeatedEnumValue(part, field, i),
                  reflection->GetRepeatedEnumValue(full, field, i))
            << field->name() << "[" << i << "]";
      } else {
        ASSERT_EQ(reflection->GetRepeatedDouble(part, field, i),
                  reflection->GetRepeatedDouble(full, field, i))
            << field->name() << "[" << i << "]";
      }
    }
  }
}

}  // namespace ik::testing

#endif  // IK_TESTS_IN_PROCESS_SERVICE_H_
