// What ikd does with bytes that are not a well-formed request, sent raw over
// a real HTTP/2 connection (grpc::GenericStub, no generated serializer), and
// with a client process killed in the middle of a large batch. Each row here
// is a row of docs/reliability.md.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <limits>
#include <string>
#include <vector>

#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "tests/hardening_util.h"
#include "tests/process_util.h"

extern char** environ;

namespace ik {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using testing::IkdProcess;

constexpr char kSolveMethod[] = "/ik.v1.IkService/Solve";
constexpr char kBatchMethod[] = "/ik.v1.IkService/SolveBatch";
constexpr char kStreamMethod[] = "/ik.v1.IkService/SolveStream";
constexpr char kSolveType[] = "ik.v1.SolveRequest";
constexpr char kBatchType[] = "ik.v1.SolveBatchRequest";
constexpr char kSolve3Method[] = "/ik.v1.IkService/Solve3";
constexpr char kSolve3BatchMethod[] = "/ik.v1.IkService/Solve3Batch";

struct RawAnswer {
  grpc::Status status;
  std::string body;  // the serialized response when status is OK
};

// Sends `bytes` as the whole request message of the unary `method`.
RawAnswer CallRaw(const std::string& address, const std::string& method,
                  const std::string& bytes) {
  grpc::GenericStub stub(testing::OwnChannel(address));
  grpc::ClientContext context;
  context.set_deadline(testing::DeadlineIn(seconds(10)));
  grpc::Slice slice(bytes);
  grpc::ByteBuffer request(&slice, 1);
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&context, method, grpc::StubOptions(), &request, &response,
                 [&done](grpc::Status status) { done.set_value(status); });
  RawAnswer answer{done.get_future().get(), ""};
  if (answer.status.ok()) {
    std::vector<grpc::Slice> slices;
    EXPECT_TRUE(response.Dump(&slices).ok());
    for (const grpc::Slice& s : slices) {
      answer.body.append(reinterpret_cast<const char*>(s.begin()), s.size());
    }
  }
  return answer;
}

// A good Solve still gets the solver's answer: the bad bytes before it left
// nothing behind.
::testing::AssertionResult ServerStillAnswers(const std::string& address) {
  auto stub = v1::IkService::NewStub(testing::OwnChannel(address));
  grpc::ClientContext context;
  context.set_deadline(testing::DeadlineIn(seconds(10)));
  const v1::SolveRequest request = testing::TestSolveRequest(3);
  v1::SolveResponse response;
  const grpc::Status status = stub->Solve(&context, request, &response);
  if (!status.ok()) {
    return ::testing::AssertionFailure() << status.error_message();
  }
  return testing::SolveIsCorrect(request, response);
}

struct BadBytes {
  const char* name;
  const char* method;
  const char* type;  // the request's message type
  std::string bytes;
};

std::string SerializedSolve() {
  return testing::TestSolveRequest(3).SerializeAsString();
}

std::string SerializedBatch() {
  return testing::TestBatchRequest(50).SerializeAsString();
}

class UnparsableRequestTest : public ::testing::TestWithParam<BadBytes> {};

// ikd parses request bytes itself (server/service/wire_codec.h), so a message
// that does not parse is INVALID_ARGUMENT naming the message type, never
// reaches the solver, and leaves the server serving.
TEST_P(UnparsableRequestTest, IsInvalidArgumentNamingTheMessageType) {
  IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const RawAnswer answer =
      CallRaw(ikd.grpc_address(), GetParam().method, GetParam().bytes);
  EXPECT_EQ(answer.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(answer.status.error_message(),
            std::string("request is not a valid ") + GetParam().type +
                " (the bytes do not parse as protobuf)");
  EXPECT_TRUE(ServerStillAnswers(ikd.grpc_address()));
  // No solve was counted for the refused call.
  const testing::Samples samples =
      testing::ScrapeMetrics(ikd.metrics_address());
  double solves = 0;
  for (const auto& [key, value] : samples) {
    if (key.rfind("ik_solves_total{", 0) == 0) solves += value;
  }
  EXPECT_EQ(solves, 1.0) << "only the good Solve after it";
  EXPECT_EQ(ikd.Stop(SIGTERM), 0) << ikd.stderr_text();
}

INSTANTIATE_TEST_SUITE_P(
    Bytes, UnparsableRequestTest,
    ::testing::Values(
        BadBytes{"garbage_solve", kSolveMethod, kSolveType,
                 std::string(16, '\xff')},
        BadBytes{"garbage_solve3", kSolve3Method, "ik.v1.Solve3Request",
                 std::string(16, '\xff')},
        BadBytes{"garbage_solve3_batch", kSolve3BatchMethod,
                 "ik.v1.Solve3BatchRequest", std::string(16, '\xff')},
        BadBytes{"garbage_batch", kBatchMethod, kBatchType,
                 std::string(16, '\xff')},
        BadBytes{"truncated_solve", kSolveMethod, kSolveType,
                 SerializedSolve().substr(0, SerializedSolve().size() / 2)},
        BadBytes{"truncated_batch", kBatchMethod, kBatchType,
                 SerializedBatch().substr(0, SerializedBatch().size() - 3)},
        // A length prefix longer than the message.
        BadBytes{"overlong_length", kSolveMethod, kSolveType,
                 std::string("\x0a\x7f", 2)}),
    [](const ::testing::TestParamInfo<BadBytes>& param_info) {
      return std::string(param_info.param.name);
    });

// On a stream, gRPC would report an unparsable message to the server as the
// client's half-close (the stream ending OK, the message dropped); ikd parses
// itself, so the stream ends INVALID_ARGUMENT naming the message's index,
// after the answers to the good messages before it.
TEST(WireInputTest, UnparsableStreamMessageEndsTheStreamNamingItsIndex) {
  IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  grpc::GenericStub stub(testing::OwnChannel(ikd.grpc_address()));
  grpc::CompletionQueue queue;
  grpc::ClientContext context;
  context.set_deadline(testing::DeadlineIn(seconds(10)));
  // Each operation is awaited before the next, so one tag suffices.
  auto await = [&queue] {
    void* tag = nullptr;
    bool ok = false;
    return queue.Next(&tag, &ok) && ok;
  };
  auto stream = stub.PrepareCall(&context, kStreamMethod, &queue);
  stream->StartCall(nullptr);
  ASSERT_TRUE(await());
  auto write = [&](const std::string& bytes) {
    grpc::Slice slice(bytes);
    grpc::ByteBuffer buffer(&slice, 1);
    stream->Write(buffer, nullptr);
    return await();
  };
  ASSERT_TRUE(write(SerializedSolve()));
  grpc::ByteBuffer answer;
  stream->Read(&answer, nullptr);
  ASSERT_TRUE(await()) << "the good message is answered";
  ASSERT_TRUE(write(std::string(16, '\xff')));
  stream->Read(&answer, nullptr);
  EXPECT_FALSE(await()) << "no answer to the garbage";
  grpc::Status status;
  stream->Finish(&status, nullptr);
  await();  // Finish always completes ok; the status is what matters
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "request[1]: request is not a valid ik.v1.SolveRequest (the bytes "
            "do not parse as protobuf)");
  queue.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (queue.Next(&tag, &ok)) {
  }
  EXPECT_TRUE(ServerStillAnswers(ikd.grpc_address()));
}

// Unknown fields (a newer client's additions) are skipped, as proto3
// requires: the answer is exactly the one for the known fields alone.
TEST(WireInputTest, UnknownFieldsAreIgnoredAndTheAnswerIsUnchanged) {
  IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::string plain = SerializedSolve();
  // Field 99 as a varint (tag 99 << 3 = 792 = 0x98 0x06) and field 100 as a
  // length-delimited blob.
  const std::string extra = plain + std::string("\x98\x06\x2a", 3) +
                            std::string("\xa2\x06\x03xyz", 6);
  const RawAnswer with_plain = CallRaw(ikd.grpc_address(), kSolveMethod, plain);
  const RawAnswer with_extra = CallRaw(ikd.grpc_address(), kSolveMethod, extra);
  ASSERT_TRUE(with_plain.status.ok()) << with_plain.status.error_message();
  ASSERT_TRUE(with_extra.status.ok()) << with_extra.status.error_message();
  EXPECT_EQ(with_extra.body, with_plain.body);
  v1::SolveResponse response;
  ASSERT_TRUE(response.ParseFromString(with_extra.body));
  EXPECT_TRUE(testing::SolveIsCorrect(testing::TestSolveRequest(3), response));
}

// An empty message is a valid SolveRequest with every field at its default,
// so validation (not the parser) answers, naming the first bad field.
TEST(WireInputTest, EmptyMessageOrWrongWireTypeIsInvalidArgumentNamingTheLimb) {
  IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const RawAnswer answer = CallRaw(ikd.grpc_address(), kSolveMethod, "");
  EXPECT_EQ(answer.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(answer.status.error_message(),
            "limb.upper_length must be finite and > 0 (at most 1e+300), got 0");
  const RawAnswer batch = CallRaw(ikd.grpc_address(), kBatchMethod, "");
  EXPECT_EQ(batch.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Field 1 (limb, a message) with the varint wire type: protobuf keeps it as
  // an unknown field, so the limb is missing.
  const RawAnswer wrong_type =
      CallRaw(ikd.grpc_address(), kSolveMethod, std::string("\x08\x01", 2));
  EXPECT_EQ(wrong_type.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(wrong_type.status.error_message(), answer.status.error_message());
  EXPECT_TRUE(ServerStillAnswers(ikd.grpc_address()));
}

// A client process killed (SIGKILL: no RST_STREAM, the socket just closes)
// while its million-target batches are being solved: the server notices,
// stops those calls between chunks, keeps no call in flight and answers the
// next client normally.
TEST(WireInputTest, ClientKilledMidBatchLeavesNothingBehind) {
  constexpr int kTargets = 1'000'000;
  IkdProcess ikd({"--max-batch", std::to_string(kTargets)});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::vector<std::string> args = {testing::BinaryPath("client/ik"),
                                         "load",
                                         "--rpc",
                                         "batch",
                                         "--batch-size",
                                         std::to_string(kTargets),
                                         "--concurrency",
                                         "2",
                                         "--duration",
                                         "60s",
                                         "--timeout-seconds",
                                         "60",
                                         "--server",
                                         ikd.grpc_address()};
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t client = -1;
  ASSERT_EQ(
      posix_spawn(&client, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  const std::string in_flight = "ik_rpc_in_flight{method=\"solve_batch\"}";
  const bool busy = testing::WaitUntil(
      [&] {
        return testing::SampleValue(
                   testing::ScrapeMetrics(ikd.metrics_address()), in_flight) >=
               1;
      },
      seconds(30));
  ::kill(client, SIGKILL);
  int wait_status = 0;
  ASSERT_EQ(::waitpid(client, &wait_status, 0), client);
  ASSERT_TRUE(busy) << "no batch was ever in flight";
  EXPECT_TRUE(testing::WaitUntil(
      [&] {
        const testing::Samples samples =
            testing::ScrapeMetrics(ikd.metrics_address());
        return !samples.empty() && samples.count(in_flight) == 1 &&
               samples.at(in_flight) == 0;
      },
      seconds(30)))
      << "a dead client's batch is still being computed";
  EXPECT_TRUE(ServerStillAnswers(ikd.grpc_address()));
  EXPECT_EQ(ikd.Stop(SIGTERM), 0) << ikd.stderr_text();
}

// ikd's log (stderr) carries no request data: it says when it starts,
// drains and stops, and (only with --verify-sample, on a wrong answer) the
// shadow verifier's failure report. Requests here carry values that would be
// recognisable anywhere in the log: good and bad, unary, batch and stream.
TEST(WireInputTest, LogCarriesNoRequestData) {
  IkdProcess ikd({"--verify-sample", "1"});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  auto stub = v1::IkService::NewStub(testing::OwnChannel(ikd.grpc_address()));
  const std::vector<std::string> marks = {"123.456789", "98765.4321",
                                          "4242.125"};
  {
    v1::SolveRequest good = testing::TestSolveRequest(1);
    good.mutable_target()->set_x(123.456789);
    grpc::ClientContext context;
    v1::SolveResponse response;
    EXPECT_TRUE(stub->Solve(&context, good, &response).ok());
  }
  {
    v1::SolveRequest bad = testing::TestSolveRequest(1);
    bad.mutable_limb()->set_upper_length(-98765.4321);
    grpc::ClientContext context;
    v1::SolveResponse response;
    EXPECT_EQ(stub->Solve(&context, bad, &response).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    v1::SolveBatchRequest batch = testing::TestBatchRequest(10);
    batch.set_target_x(3, 4242.125);
    batch.add_target_x(4242.125);  // mismatched arrays
    grpc::ClientContext context;
    v1::SolveBatchResponse response;
    EXPECT_EQ(stub->SolveBatch(&context, batch, &response).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext context;
    auto stream = stub->SolveStream(&context);
    v1::SolveRequest bad = testing::TestSolveRequest(2);
    bad.mutable_target()->set_y(std::numeric_limits<double>::quiet_NaN());
    bad.mutable_target()->set_x(4242.125);
    EXPECT_TRUE(stream->Write(bad));
    stream->WritesDone();
    v1::SolveResponse response;
    while (stream->Read(&response)) {
    }
    EXPECT_EQ(stream->Finish().error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  ASSERT_EQ(ikd.Stop(SIGTERM), 0);
  const std::string& log = ikd.stderr_text();
  EXPECT_NE(log.find("ikd listening grpc="), std::string::npos) << log;
  EXPECT_NE(log.find("ikd: stopped"), std::string::npos) << log;
  for (const std::string& mark : marks) {
    EXPECT_EQ(log.find(mark), std::string::npos)
        << "request data '" << mark << "' in the log:\n"
        << log;
  }
}

}  // namespace
}  // namespace ik
