// The HTTP/JSON gateway (server/gateway/http_gateway.h) against a real
// in-process ikd on ephemeral loopback ports, over plain HTTP sockets: JSON
// answers equal the gRPC answers (planar and spatial), every bad-input row gets
// its HTTP status and the gRPC message, limits, draining, /healthz, static
// files, metrics; and the ikd binary's --http-listen flag and startup line.
#include "server/gateway/http_gateway.h"

#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "server/ikd_server.h"
#include "tests/bad_input_cases.h"
#include "tests/in_process_service.h"
#include "tests/process_util.h"
#include "tests/service_requests.h"

namespace ik::server {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr char kPromtool[] = "/usr/bin/promtool";

std::string ToJson(const google::protobuf::Message& message) {
  std::string json;
  EXPECT_TRUE(google::protobuf::util::MessageToJsonString(message, &json).ok());
  return json;
}

// The error body's fields; fails the test when it is not {"code","message"}.
struct ErrorBody {
  std::string code;
  std::string message;
};
// Parsed with nlohmann-json, not protobuf's google.protobuf.Struct: an
// independent parser, and Struct's inline Map code crashes a ThreadSanitizer
// build linked against Debian's uninstrumented libprotobuf.
ErrorBody ParseError(const std::string& body) {
  const nlohmann::json error = nlohmann::json::parse(body, nullptr, false);
  EXPECT_TRUE(error.is_object()) << body;
  if (!error.is_object()) return {};
  EXPECT_EQ(error.size(), 2u) << body;
  const auto text = [&error](const char* key) {
    const auto it = error.find(key);
    return it != error.end() && it->is_string() ? it->get<std::string>()
                                                : std::string();
  };
  return {text("code"), text("message")};
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string ReadSourceFile(const std::string& relative) {
  return ReadFile(std::string(IK_SOURCE_DIR) + "/" + relative);
}

v1::SolveBatchRequest MakeBatch(int targets) {
  v1::SolveBatchRequest batch;
  batch.mutable_limb()->set_upper_length(104);
  batch.mutable_limb()->set_lower_length(185);
  batch.set_bend(v1::BEND_NEGATIVE);
  for (int i = 0; i < targets; ++i) {
    batch.add_target_x(-320 + 7.3 * i);
    batch.add_target_y(250 - 5.1 * i);
  }
  return batch;
}

v1::Solve3Request MakeRequest3(double x, double y, double z) {
  v1::Solve3Request request;
  testing::SetVec3(request.mutable_limb()->mutable_root(), 1.5, -2, 0.5);
  request.mutable_limb()->set_upper_length(104);
  request.mutable_limb()->set_lower_length(185);
  testing::SetVec3(request.mutable_target(), x, y, z);
  testing::SetVec3(request.mutable_pole(), 0, 50, 80);
  return request;
}

// The gateway's answer format: canonical JSON with every field printed.
std::string CanonicalJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string json;
  EXPECT_TRUE(
      google::protobuf::util::MessageToJsonString(message, &json, options)
          .ok());
  return json + "\n";
}

// Field for field, with an unset field equal to its default: protobuf's JSON
// parser reads the printed "-0" (e.g. a bend_normal component) as an unset
// +0, so a strict Equals would see a field missing (the bytes are checked
// separately).
bool FieldEqual(const google::protobuf::Message& a,
                const google::protobuf::Message& b) {
  google::protobuf::util::MessageDifferencer differencer;
  differencer.set_message_field_comparison(
      google::protobuf::util::MessageDifferencer::EQUIVALENT);
  return differencer.Compare(a, b);
}

class HttpGatewayTest : public testing::InProcessServiceTest {
 protected:
  // Draining tests keep a stream open through several calls.
  HttpGatewayTest() { grace_period_seconds_ = 10; }

  void SetUp() override { StartServer({}); }

  // The in-process server with metrics and the gateway on ephemeral ports.
  void StartServer(ServerOptions options) {
    options.http_listen = "127.0.0.1:0";
    InProcessServiceTest::StartServer(options, /*metrics=*/true);
    ASSERT_THAT(server_->http_address(), StartsWith("127.0.0.1:"));
    ASSERT_NE(server_->http_address(), "127.0.0.1:0");
  }

  testing::HttpResponse Post(const std::string& path, const std::string& body) {
    return testing::HttpRequest(server_->http_address(), "POST", path, body);
  }

  // The error of a failing HTTP call and of the same gRPC call must agree:
  // code name, message, and the HTTP status of the code.
  void ExpectSameError(const testing::HttpResponse& http,
                       const grpc::Status& grpc_status, int http_status) {
    ASSERT_FALSE(grpc_status.ok());
    EXPECT_EQ(http.status, http_status) << http.body;
    EXPECT_EQ(HeaderValue(http, "Content-Type"), "application/json");
    const ErrorBody error = ParseError(http.body);
    EXPECT_EQ(error.code, GrpcCodeName(grpc_status.error_code()));
    EXPECT_EQ(error.message, grpc_status.error_message());
  }

  // Each row of a bad-input table over gRPC (InProcessServiceTest's
  // check), and the same error as HTTP 400 from POST `path`.
  template <typename Request, typename Response>
  void ExpectBadInputRows(
      const std::vector<testing::BadInputCase<Request>>& cases,
      const std::string& path, UnaryMethod<Request, Response> method) {
    const std::vector<grpc::Status> statuses =
        InProcessServiceTest::ExpectBadInputRows(cases, method);
    ASSERT_EQ(statuses.size(), cases.size());
    for (std::size_t i = 0; i < cases.size(); ++i) {
      SCOPED_TRACE(cases[i].name);
      ExpectSameError(Post(path, ToJson(cases[i].request)), statuses[i], 400);
    }
  }

  void StartServerWithMaxBatch100() {
    ServerOptions options;
    options.max_batch = 100;
    StartServer(options);
  }

  // `batch` (101 targets, the server started by StartServerWithMaxBatch100)
  // is RESOURCE_EXHAUSTED naming the limit from the gRPC `method`, and the
  // same error as HTTP 413 from POST `path`.
  template <typename Request, typename Response>
  void ExpectBatchOverTheLimit(const Request& batch, const std::string& path,
                               UnaryMethod<Request, Response> method,
                               const std::string& entries = "targets") {
    Response response;
    const grpc::Status grpc_status =
        (stub_.get()->*method)(Context().get(), batch, &response);
    EXPECT_EQ(grpc_status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_EQ(
        grpc_status.error_message(),
        "batch of 101 " + entries + " exceeds the server's --max-batch of 100");
    ExpectSameError(Post(path, ToJson(batch)), grpc_status, 413);
  }

  // A body of `limit_bytes` + 1 to `path` is refused before it is parsed:
  // 413 naming the limit and the `flag` (of value `cap`) it follows from. One
  // of exactly `limit_bytes` is parsed (and, all blanks, is no JSON: 400).
  void ExpectBodyLimit(const std::string& path, std::size_t limit_bytes,
                       int cap, const std::string& flag = "--max-batch") {
    const std::string huge(limit_bytes + 1, ' ');
    const testing::HttpResponse http = Post(path, huge);
    EXPECT_EQ(http.status, 413);
    const ErrorBody error = ParseError(http.body);
    EXPECT_EQ(error.code, "RESOURCE_EXHAUSTED");
    EXPECT_EQ(error.message, "request body of " + std::to_string(huge.size()) +
                                 " bytes exceeds the limit of " +
                                 std::to_string(limit_bytes) +
                                 " bytes (set by the server's " + flag +
                                 " of " + std::to_string(cap) + ")");
    EXPECT_EQ(Post(path, std::string(limit_bytes, ' ')).status, 400);
  }
};

TEST_F(HttpGatewayTest, SolveJsonEqualsTheGrpcAnswer) {
  std::vector<std::pair<double, double>> targets = {
      {1.5, -2},  {290.5, -2}, {1.5, 79},   {1.5, 10},
      {400, 300}, {150, 160},  {226.5, -2}, {-60.25, 33.125}};
  for (double x = -320; x <= 320; x += 80) {
    for (double y = -300; y <= 300; y += 100) targets.push_back({x, y});
  }
  std::set<int> outcomes;
  for (const auto& [x, y] : targets) {
    for (v1::Bend bend : {v1::BEND_POSITIVE, v1::BEND_NEGATIVE}) {
      v1::SolveRequest request = testing::PlanarRequest(x, y);
      request.set_bend(bend);
      v1::SolveResponse expected;
      ASSERT_TRUE(stub_->Solve(Context().get(), request, &expected).ok());
      const testing::HttpResponse http = Post("/v1/solve", ToJson(request));
      ASSERT_EQ(http.status, 200) << http.body;
      EXPECT_EQ(HeaderValue(http, "Content-Type"), "application/json");
      v1::SolveResponse answer;
      ASSERT_TRUE(
          google::protobuf::util::JsonStringToMessage(http.body, &answer).ok())
          << http.body;
      // Bit for bit: the JSON doubles round-trip.
      EXPECT_TRUE(
          google::protobuf::util::MessageDifferencer::Equals(answer, expected))
          << http.body << "\nvs gRPC " << expected.ShortDebugString();
      outcomes.insert(answer.outcome());
    }
  }
  EXPECT_EQ(outcomes.size(), 5u);  // every outcome but LIMITED
}

TEST_F(HttpGatewayTest, AnswersPrintEveryFieldInCanonicalJson) {
  // Zeros are printed too (a client needs no defaults); enums by name,
  // fields in lowerCamelCase; the proto field names are accepted as input.
  const testing::HttpResponse http =
      Post("/v1/solve", R"({"limb":{"upper_length":104,"lower_length":185},)"
                        R"("target":{"x":400,"y":0}})");
  ASSERT_EQ(http.status, 200) << http.body;
  EXPECT_THAT(http.body, HasSubstr(R"("outcome":"TOO_FAR")"));
  EXPECT_THAT(http.body, HasSubstr(R"("elbowAngle":0)"));
  EXPECT_THAT(http.body, HasSubstr(R"("missDistance":111)"));
  EXPECT_THAT(http.body, ::testing::Not(HasSubstr("otherPose")));
}

TEST_F(HttpGatewayTest, BatchJsonEqualsTheGrpcAnswer) {
  for (int size : {0, 1, 97}) {
    const v1::SolveBatchRequest batch = MakeBatch(size);
    v1::SolveBatchResponse expected;
    ASSERT_TRUE(stub_->SolveBatch(Context().get(), batch, &expected).ok());
    const testing::HttpResponse http = Post("/v1/solve:batch", ToJson(batch));
    ASSERT_EQ(http.status, 200) << http.body;
    v1::SolveBatchResponse answer;
    ASSERT_TRUE(
        google::protobuf::util::JsonStringToMessage(http.body, &answer).ok());
    EXPECT_TRUE(
        google::protobuf::util::MessageDifferencer::Equals(answer, expected))
        << size;
    EXPECT_EQ(answer.outcome_size(), size);
  }
}

// Every bad-input row of the API (tests/bad_input_cases.h, docs/api.md): the
// same code and message over HTTP as over gRPC, with the code's HTTP status.
// NaN and infinities travel as the JSON strings "NaN", "-Infinity".
TEST_F(HttpGatewayTest, BadSolveInputGetsTheGrpcCodeAndMessage) {
  ExpectBadInputRows(testing::BadSolveCases(), "/v1/solve",
                     &v1::IkService::Stub::Solve);
}

// answerFields (or answer_fields) as enum names, as the protobuf JSON mapping
// has them: the answer equals gRPC's for the same request, with the arrays
// not asked for printed empty; names and values the API refuses are 400.
TEST_F(HttpGatewayTest, BatchAnswerFieldsAreHonoured) {
  v1::SolveBatchRequest batch = MakeBatch(50);
  batch.add_answer_fields(v1::BATCH_ANSWER_FIELD_ANGLES);
  v1::SolveBatchResponse expected;
  ASSERT_TRUE(stub_->SolveBatch(Context().get(), batch, &expected).ok());
  ASSERT_EQ(expected.shoulder_angle_size(), 50);
  std::string body = ToJson(MakeBatch(50));
  ASSERT_EQ(body.back(), '}');
  body.pop_back();
  for (const std::string key : {"answer_fields", "answerFields"}) {
    const testing::HttpResponse http =
        Post("/v1/solve:batch",
             body + ",\"" + key + "\":[\"BATCH_ANSWER_FIELD_ANGLES\"]}");
    ASSERT_EQ(http.status, 200) << http.body;
    EXPECT_THAT(http.body, HasSubstr(R"("endX":[])"));
    EXPECT_THAT(http.body, HasSubstr(R"("missDistance":[])"));
    v1::SolveBatchResponse answer;
    ASSERT_TRUE(
        google::protobuf::util::JsonStringToMessage(http.body, &answer).ok());
    EXPECT_TRUE(
        google::protobuf::util::MessageDifferencer::Equals(answer, expected))
        << key;
  }

  const testing::HttpResponse unknown =
      Post("/v1/solve:batch",
           body + R"(,"answerFields":["BATCH_ANSWER_FIELD_NOPE"]})");
  EXPECT_EQ(unknown.status, 400) << unknown.body;
  EXPECT_THAT(ParseError(unknown.body).message,
              HasSubstr("ik.v1.SolveBatchRequest"));

  v1::SolveBatchRequest planar_elbow = MakeBatch(3);
  planar_elbow.add_answer_fields(v1::BATCH_ANSWER_FIELD_ELBOW);
  v1::SolveBatchResponse planar_response;
  const grpc::Status planar_status =
      stub_->SolveBatch(Context().get(), planar_elbow, &planar_response);
  EXPECT_THAT(planar_status.error_message(),
              HasSubstr("got BATCH_ANSWER_FIELD_ELBOW (4)"));
  ExpectSameError(Post("/v1/solve:batch", ToJson(planar_elbow)), planar_status,
                  400);
  v1::Solve3BatchRequest spatial_unspecified =
      testing::SpreadSolve3Batch(3, false);
  spatial_unspecified.add_answer_fields(v1::BATCH_ANSWER_FIELD_UNSPECIFIED);
  v1::Solve3BatchResponse spatial_response;
  const grpc::Status spatial_status = stub_->Solve3Batch(
      Context().get(), spatial_unspecified, &spatial_response);
  EXPECT_THAT(spatial_status.error_message(),
              HasSubstr("got BATCH_ANSWER_FIELD_UNSPECIFIED (0)"));
  ExpectSameError(Post("/v1/solve3:batch", ToJson(spatial_unspecified)),
                  spatial_status, 400);

  v1::Solve3BatchRequest spatial = testing::SpreadSolve3Batch(20, true);
  spatial.add_answer_fields(v1::BATCH_ANSWER_FIELD_ELBOW);
  v1::Solve3BatchResponse spatial_expected;
  ASSERT_TRUE(
      stub_->Solve3Batch(Context().get(), spatial, &spatial_expected).ok());
  const testing::HttpResponse http = Post("/v1/solve3:batch", ToJson(spatial));
  ASSERT_EQ(http.status, 200) << http.body;
  EXPECT_THAT(http.body, HasSubstr(R"("elbowAngle":[])"));
  v1::Solve3BatchResponse answer;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(http.body, &answer).ok());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(
      answer, spatial_expected));
  EXPECT_EQ(answer.elbow_x_size(), 20);
}

TEST_F(HttpGatewayTest, BadBatchInputGetsTheGrpcCodeAndMessage) {
  ExpectBadInputRows(testing::BadSolveBatchCases(), "/v1/solve:batch",
                     &v1::IkService::Stub::SolveBatch);
}

TEST_F(HttpGatewayTest, BatchOverTheLimitIs413) {
  StartServerWithMaxBatch100();
  ExpectBatchOverTheLimit(MakeBatch(101), "/v1/solve:batch",
                          &v1::IkService::Stub::SolveBatch);
  // A body over the planar routes' limit is refused before it is parsed.
  ExpectBodyLimit("/v1/solve", MaxHttpBodyBytes(kSolveBatchShape, 100), 100);
  EXPECT_EQ(Post("/v1/solve:batch", ToJson(MakeBatch(100))).status, 200);
}

TEST_F(HttpGatewayTest, Solve3JsonEqualsTheGrpcAnswer) {
  // Every 3D outcome, degenerate poles, and stretch and soften.
  const std::vector<std::array<double, 3>> targets = {
      {150, 160, -20}, {400, 300, 10}, {290.5, -2, 0.5},      {1.5, 79, 0.5},
      {1.5, -2, 0.5},  {1.5, 10, 0.5}, {-60.25, 33.125, 200}, {0, 50, 80},
      {-120, -90, 40}, {10, 300, -100}};
  std::set<int> outcomes;
  for (const auto& [x, y, z] : targets) {
    for (int variant = 0; variant < 4; ++variant) {
      v1::Solve3Request request = MakeRequest3(x, y, z);
      if (variant == 1) {
        request.mutable_stretch()->set_enabled(true);
        request.mutable_stretch()->set_max_ratio(1.3);
      }
      if (variant == 2) request.set_soften(0.4);
      if (variant == 3) *request.mutable_pole() = request.target();
      v1::Solve3Response expected;
      ASSERT_TRUE(stub_->Solve3(Context().get(), request, &expected).ok());
      const testing::HttpResponse http = Post("/v1/solve3", ToJson(request));
      ASSERT_EQ(http.status, 200) << http.body;
      EXPECT_EQ(HeaderValue(http, "Content-Type"), "application/json");
      // Byte for byte the canonical JSON of the gRPC answer ...
      EXPECT_EQ(http.body, CanonicalJson(expected));
      // ... and field for field (the JSON doubles round-trip).
      v1::Solve3Response answer;
      ASSERT_TRUE(
          google::protobuf::util::JsonStringToMessage(http.body, &answer).ok())
          << http.body;
      EXPECT_TRUE(FieldEqual(answer, expected))
          << http.body << "\nvs gRPC " << expected.ShortDebugString();
      outcomes.insert(answer.outcome());
    }
  }
  // REACHED, REACHED_SINGULAR, TOO_FAR, TOO_CLOSE, TARGET_AT_ROOT.
  EXPECT_EQ(outcomes.size(), 5u);
}

TEST_F(HttpGatewayTest, Solve3BatchJsonEqualsTheGrpcAnswer) {
  for (int size : {0, 1, 97}) {
    for (int variant = 0; variant < 4; ++variant) {
      v1::Solve3BatchRequest batch =
          testing::SpreadSolve3Batch(size, variant % 2 == 1);
      if (variant == 2) {
        batch.mutable_stretch()->set_enabled(true);
        batch.mutable_stretch()->set_max_ratio(1.2);
      }
      if (variant == 3) batch.set_soften(0.3);
      v1::Solve3BatchResponse expected;
      ASSERT_TRUE(stub_->Solve3Batch(Context().get(), batch, &expected).ok());
      const testing::HttpResponse http =
          Post("/v1/solve3:batch", ToJson(batch));
      ASSERT_EQ(http.status, 200) << http.body;
      EXPECT_EQ(http.body, CanonicalJson(expected)) << size << " " << variant;
      v1::Solve3BatchResponse answer;
      ASSERT_TRUE(
          google::protobuf::util::JsonStringToMessage(http.body, &answer).ok());
      EXPECT_TRUE(FieldEqual(answer, expected)) << size << " " << variant;
      EXPECT_EQ(answer.outcome_size(), size);
      EXPECT_EQ(answer.stretch_factor_size(), variant == 2 ? size : 0);
      EXPECT_EQ(answer.soften_distance_size(), variant == 3 ? size : 0);
    }
  }
}

TEST_F(HttpGatewayTest, BadSolve3InputGetsTheGrpcCodeAndMessage) {
  ExpectBadInputRows(testing::BadSolve3Cases(), "/v1/solve3",
                     &v1::IkService::Stub::Solve3);
}

TEST_F(HttpGatewayTest, BadSolve3BatchInputGetsTheGrpcCodeAndMessage) {
  ExpectBadInputRows(testing::BadSolve3BatchCases(), "/v1/solve3:batch",
                     &v1::IkService::Stub::Solve3Batch);
}

TEST_F(HttpGatewayTest, Solve3BatchOverTheLimitIs413) {
  StartServerWithMaxBatch100();
  ExpectBatchOverTheLimit(testing::SpreadSolve3Batch(101, false),
                          "/v1/solve3:batch",
                          &v1::IkService::Stub::Solve3Batch);
  // A full batch with per-target poles of long doubles fits the 3D body
  // limit (larger than the planar one) ...
  v1::Solve3BatchRequest full = testing::SpreadSolve3Batch(100, true);
  for (int i = 0; i < 100; ++i) {
    full.set_target_x(i, -123.45678901234567 + i * 1e-13);
    full.set_pole_z(i, -98.765432109876543 - i * 1e-13);
  }
  const std::string full_json = ToJson(full);
  EXPECT_GT(full_json.size(),
            MaxHttpBodyBytes(kSolveBatchShape, 100) - 64 * 1024);
  EXPECT_LE(full_json.size(), MaxHttpBodyBytes(kSolve3BatchShape, 100));
  EXPECT_EQ(Post("/v1/solve3:batch", full_json).status, 200);
  // ... and a body over the spatial routes' limit is refused unparsed, on
  // both spatial paths.
  ExpectBodyLimit("/v1/solve3:batch", MaxHttpBodyBytes(kSolve3BatchShape, 100),
                  100);
  ExpectBodyLimit("/v1/solve3", MaxHttpBodyBytes(kSolve3BatchShape, 100), 100);
}

TEST_F(HttpGatewayTest, SolveJointsJsonEqualsTheGrpcAnswer) {
  v1::SolveJointsRequest twisted = testing::StraightArmJointsRequest();
  twisted.set_twist_angle(0.5);
  twisted.set_weight(0.5);
  twisted.mutable_end_rotation()->set_z(1);
  for (const v1::SolveJointsRequest& request :
       {testing::StraightArmJointsRequest(), twisted,
        testing::SpreadSolveJointsBatch(5, true).chains(3)}) {
    v1::SolveJointsResponse expected;
    ASSERT_TRUE(stub_->SolveJoints(Context().get(), request, &expected).ok());
    const testing::HttpResponse http =
        Post("/v1/solve_joints", ToJson(request));
    ASSERT_EQ(http.status, 200) << http.body;
    EXPECT_EQ(HeaderValue(http, "Content-Type"), "application/json");
    EXPECT_EQ(http.body, CanonicalJson(expected));
    v1::SolveJointsResponse answer;
    ASSERT_TRUE(
        google::protobuf::util::JsonStringToMessage(http.body, &answer).ok());
    EXPECT_TRUE(FieldEqual(answer, expected));
  }
}

TEST_F(HttpGatewayTest, SolveJointsBatchJsonEqualsTheGrpcAnswer) {
  for (int size : {0, 1, 37}) {
    for (const bool every_option : {false, true}) {
      const v1::SolveJointsBatchRequest batch =
          testing::SpreadSolveJointsBatch(size, every_option);
      v1::SolveJointsBatchResponse expected;
      ASSERT_TRUE(
          stub_->SolveJointsBatch(Context().get(), batch, &expected).ok());
      const testing::HttpResponse http =
          Post("/v1/solve_joints:batch", ToJson(batch));
      ASSERT_EQ(http.status, 200) << http.body;
      EXPECT_EQ(http.body, CanonicalJson(expected)) << size;
      v1::SolveJointsBatchResponse answer;
      ASSERT_TRUE(
          google::protobuf::util::JsonStringToMessage(http.body, &answer).ok());
      EXPECT_TRUE(FieldEqual(answer, expected)) << size;
      EXPECT_EQ(answer.chains_size(), size);
    }
  }
}

TEST_F(HttpGatewayTest, BadSolveJointsInputGetsTheGrpcCodeAndMessage) {
  ExpectBadInputRows(testing::BadSolveJointsCases(), "/v1/solve_joints",
                     &v1::IkService::Stub::SolveJoints);
}

TEST_F(HttpGatewayTest, BadSolveJointsBatchInputGetsTheGrpcCodeAndMessage) {
  ExpectBadInputRows(testing::BadSolveJointsBatchCases(),
                     "/v1/solve_joints:batch",
                     &v1::IkService::Stub::SolveJointsBatch);
}

TEST_F(HttpGatewayTest, SolveJointsBatchOverTheLimitIs413) {
  StartServerWithMaxBatch100();
  ExpectBatchOverTheLimit(testing::SpreadSolveJointsBatch(101, true),
                          "/v1/solve_joints:batch",
                          &v1::IkService::Stub::SolveJointsBatch, "chains");
  // A full batch of chains with every option fits the joints' body limit,
  // and one over it is refused unparsed, on both joints paths.
  const std::string full_json =
      ToJson(testing::SpreadSolveJointsBatch(100, true));
  EXPECT_LE(full_json.size(), MaxHttpBodyBytes(kSolveJointsBatchShape, 100));
  EXPECT_EQ(Post("/v1/solve_joints:batch", full_json).status, 200);
  ExpectBodyLimit("/v1/solve_joints:batch",
                  MaxHttpBodyBytes(kSolveJointsBatchShape, 100), 100);
  ExpectBodyLimit("/v1/solve_joints",
                  MaxHttpBodyBytes(kSolveJointsBatchShape, 100), 100);
}

TEST_F(HttpGatewayTest, SolveJointsBodyLimitFollowsMaxChainsWhenItBinds) {
  ServerOptions options;
  options.max_batch = 100;
  options.max_chains = 20;
  StartServer(options);
  // The chains' routes are sized at --max-chains; the targets' routes still
  // at --max-batch.
  ExpectBodyLimit("/v1/solve_joints:batch",
                  MaxHttpBodyBytes(kSolveJointsBatchShape, 20), 20,
                  "--max-chains");
  ExpectBodyLimit("/v1/solve_joints",
                  MaxHttpBodyBytes(kSolveJointsBatchShape, 20), 20,
                  "--max-chains");
  ExpectBodyLimit("/v1/solve3:batch", MaxHttpBodyBytes(kSolve3BatchShape, 100),
                  100);
}

TEST_F(HttpGatewayTest, BadJsonIs400NamingTheParseError) {
  const struct {
    std::string path;
    std::string body;
    std::string type;
  } cases[] = {
      {"/v1/solve", "{\"limb\":", "ik.v1.SolveRequest"},
      {"/v1/solve", "", "ik.v1.SolveRequest"},
      {"/v1/solve", R"({"no_such_field":1})", "ik.v1.SolveRequest"},
      {"/v1/solve", R"({"target":{"x":"east"}})", "ik.v1.SolveRequest"},
      {"/v1/solve:batch", "[1,2]", "ik.v1.SolveBatchRequest"},
      {"/v1/solve3", R"({"pole":{"w":1}})", "ik.v1.Solve3Request"},
      {"/v1/solve3:batch", R"({"targetX":"many"})", "ik.v1.Solve3BatchRequest"},
      {"/v1/solve_joints", R"({"weight":"heavy"})", "ik.v1.SolveJointsRequest"},
      {"/v1/solve_joints:batch", R"({"chains":[{"rootJoint":7}]})",
       "ik.v1.SolveJointsBatchRequest"},
  };
  for (const auto& c : cases) {
    const testing::HttpResponse http = Post(c.path, c.body);
    EXPECT_EQ(http.status, 400) << c.body;
    const ErrorBody error = ParseError(http.body);
    EXPECT_EQ(error.code, "INVALID_ARGUMENT");
    EXPECT_THAT(error.message,
                StartsWith("request body is not a JSON " + c.type + ": "))
        << c.body;
    // The parser's own reason follows.
    EXPECT_GT(
        error.message.size(),
        std::string("request body is not a JSON : ").size() + c.type.size())
        << error.message;
  }
  EXPECT_THAT(
      ParseError(Post("/v1/solve", R"({"no_such_field":1})").body).message,
      HasSubstr("no_such_field"));
  // The parser names the field it could not read.
  EXPECT_THAT(ParseError(Post("/v1/solve_joints", R"({"weight":"heavy"})").body)
                  .message,
              HasSubstr("weight"));
  EXPECT_THAT(ParseError(Post("/v1/solve_joints:batch",
                              R"({"chains":[{"rootJoint":7}]})")
                             .body)
                  .message,
              HasSubstr("chains[0].root_joint"));
}

TEST_F(HttpGatewayTest, UnknownPathsAre404AndWrongMethods405) {
  const std::string& address = server_->http_address();
  testing::HttpResponse http = testing::HttpRequest(address, "GET", "/nope");
  EXPECT_EQ(http.status, 404);
  EXPECT_EQ(ParseError(http.body).code, "NOT_FOUND");
  // Code first, then message; escaped by protobuf's JSON printer.
  EXPECT_EQ(
      http.body,
      "{\"code\":\"NOT_FOUND\",\"message\":\"no such path: /nope (the API "
      "is POST /v1/solve, /v1/solve:batch, /v1/solve3, /v1/solve3:batch, "
      "/v1/solve_joints and /v1/solve_joints:batch)\"}\n");
  EXPECT_THAT(ParseError(http.body).message, HasSubstr("/nope"));
  EXPECT_EQ(Post("/v1/solve3x", "{}").status, 404);
  http = testing::HttpRequest(address, "GET", "/v1/solve");
  EXPECT_EQ(http.status, 405);
  EXPECT_EQ(HeaderValue(http, "Allow"), "POST");
  EXPECT_EQ(ParseError(http.body).code, "UNIMPLEMENTED");
  EXPECT_EQ(
      testing::HttpRequest(address, "PUT", "/v1/solve:batch", "{}").status,
      405);
  for (const char* path : {"/v1/solve3", "/v1/solve3:batch", "/v1/solve_joints",
                           "/v1/solve_joints:batch"}) {
    http = testing::HttpRequest(address, "GET", path);
    EXPECT_EQ(http.status, 405) << path;
    EXPECT_EQ(HeaderValue(http, "Allow"), "POST") << path;
  }
  http = Post("/healthz", "{}");
  EXPECT_EQ(http.status, 405);
  EXPECT_EQ(HeaderValue(http, "Allow"), "GET, HEAD");
  EXPECT_EQ(Post("/index.html", "{}").status, 405);
}

TEST_F(HttpGatewayTest, ServesThePlaygroundWithContentTypes) {
  const struct {
    std::string path;
    std::string file;
    std::string type;
  } files[] = {
      {"/", "client/web/index.html", "text/html; charset=utf-8"},
      {"/index.html", "client/web/index.html", "text/html; charset=utf-8"},
      {"/playground.js", "client/web/playground.js",
       "text/javascript; charset=utf-8"},
      {"/style.css", "client/web/style.css", "text/css; charset=utf-8"},
      {"/rig.html", "client/web/rig.html", "text/html; charset=utf-8"},
      {"/rig.js", "client/web/rig.js", "text/javascript; charset=utf-8"},
      // Debian's libjs-three, embedded at build time.
      {"/three/three.min.js", IK_THREE_DIR "/three.min.js",
       "text/javascript; charset=utf-8"},
      {"/three/OrbitControls.js",
       IK_THREE_DIR "/examples/js/controls/OrbitControls.js",
       "text/javascript; charset=utf-8"},
  };
  for (const auto& f : files) {
    const testing::HttpResponse http =
        testing::HttpRequest(server_->http_address(), "GET", f.path);
    EXPECT_EQ(http.status, 200) << f.path;
    EXPECT_EQ(HeaderValue(http, "Content-Type"), f.type) << f.path;
    const std::string expected =
        f.file.starts_with("/") ? ReadFile(f.file) : ReadSourceFile(f.file);
    EXPECT_FALSE(expected.empty()) << f.file;
    EXPECT_EQ(http.body, expected) << f.path;
  }
  // HEAD: headers only.
  const testing::HttpResponse head =
      testing::HttpRequest(server_->http_address(), "HEAD", "/style.css");
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.body, "");
  // civetweb serves no files of its own (no document root).
  EXPECT_EQ(
      testing::HttpRequest(server_->http_address(), "GET", "/../CMakeLists.txt")
          .status,
      404);
}

TEST(ContentTypeForTest, ByExtension) {
  EXPECT_EQ(ContentTypeFor("/a.html"), "text/html; charset=utf-8");
  EXPECT_EQ(ContentTypeFor("/a.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(ContentTypeFor("/a.css"), "text/css; charset=utf-8");
  EXPECT_EQ(ContentTypeFor("/a.png"), "image/png");
  EXPECT_EQ(ContentTypeFor("/a.svg"), "image/svg+xml");
  EXPECT_EQ(ContentTypeFor("/a.json"), "application/json");
  EXPECT_EQ(ContentTypeFor("/a.html.bak"), "application/octet-stream");
  EXPECT_EQ(ContentTypeFor("js"), "application/octet-stream");
}

TEST(HttpStatusForTest, MapsTheGrpcCodes) {
  EXPECT_EQ(HttpStatusFor(grpc::StatusCode::OK), 200);
  EXPECT_EQ(HttpStatusFor(grpc::StatusCode::INVALID_ARGUMENT), 400);
  EXPECT_EQ(HttpStatusFor(grpc::StatusCode::RESOURCE_EXHAUSTED), 413);
  EXPECT_EQ(HttpStatusFor(grpc::StatusCode::UNAVAILABLE), 503);
  EXPECT_EQ(HttpStatusFor(grpc::StatusCode::INTERNAL), 500);
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::RESOURCE_EXHAUSTED),
            "RESOURCE_EXHAUSTED");
}

TEST_F(HttpGatewayTest, DrainingAnswers503ThenTheGatewayStops) {
  const std::string address = server_->http_address();
  int status = 0;
  EXPECT_EQ(testing::HttpGet(address, "/healthz", &status),
            "{\"status\":\"SERVING\"}\n");
  EXPECT_EQ(status, 200);
  // An open gRPC stream keeps the drain going until it closes.
  grpc::ClientContext stream_context;
  auto stream = stub_->SolveStream(&stream_context);
  ASSERT_TRUE(stream->Write(testing::PlanarRequest(100, 100)));
  v1::SolveResponse streamed;
  ASSERT_TRUE(stream->Read(&streamed));
  auto shutdown =
      std::async(std::launch::async, [this] { server_->Shutdown(); });
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(5);
  std::string health;
  while (std::chrono::steady_clock::now() < deadline) {
    health = testing::HttpGet(address, "/healthz", &status);
    if (status == 503) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(status, 503);
  EXPECT_EQ(health, "{\"status\":\"NOT_SERVING\"}\n");
  v1::SolveResponse response;
  const grpc::Status grpc_status =
      stub_->Solve(Context().get(), testing::PlanarRequest(1, 1), &response);
  EXPECT_EQ(grpc_status.error_code(), grpc::StatusCode::UNAVAILABLE);
  ExpectSameError(Post("/v1/solve", ToJson(testing::PlanarRequest(1, 1))),
                  grpc_status, 503);
  ExpectSameError(Post("/v1/solve:batch", ToJson(MakeBatch(3))), grpc_status,
                  503);
  v1::Solve3Response response3;
  const grpc::Status grpc_status3 =
      stub_->Solve3(Context().get(), MakeRequest3(1, 1, 1), &response3);
  EXPECT_EQ(grpc_status3.error_code(), grpc::StatusCode::UNAVAILABLE);
  ExpectSameError(Post("/v1/solve3", ToJson(MakeRequest3(1, 1, 1))),
                  grpc_status3, 503);
  ExpectSameError(
      Post("/v1/solve3:batch", ToJson(testing::SpreadSolve3Batch(3, true))),
      grpc_status3, 503);
  // The page itself is still served while draining.
  EXPECT_EQ(testing::HttpRequest(address, "GET", "/").status, 200);
  stream->WritesDone();
  while (stream->Read(&streamed)) {
  }
  stream->Finish();
  shutdown.get();
  // Stopped: nothing listens any more.
  EXPECT_EQ(testing::HttpRequest(address, "GET", "/healthz").status, 0);
}

TEST_F(HttpGatewayTest, RecordsMetricsUnderHttpMethodLabels) {
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(
        Post("/v1/solve", ToJson(testing::PlanarRequest(100, 20 * i))).status,
        200);
  }
  v1::SolveRequest bad = testing::PlanarRequest(1, 1);
  bad.mutable_limb()->set_upper_length(-1);
  ASSERT_EQ(Post("/v1/solve", ToJson(bad)).status, 400);
  ASSERT_EQ(Post("/v1/solve:batch", ToJson(MakeBatch(5))).status, 200);
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(Post("/v1/solve3", ToJson(MakeRequest3(100, 20 * i, 5))).status,
              200);
  }
  v1::Solve3Request bad3 = MakeRequest3(1, 1, 1);
  bad3.set_soften(1.5);
  ASSERT_EQ(Post("/v1/solve3", ToJson(bad3)).status, 400);
  ASSERT_EQ(
      Post("/v1/solve3:batch", ToJson(testing::SpreadSolve3Batch(7, true)))
          .status,
      200);
  v1::Solve3BatchRequest bad_batch3 = testing::SpreadSolve3Batch(7, true);
  bad_batch3.add_target_z(1);
  ASSERT_EQ(Post("/v1/solve3:batch", ToJson(bad_batch3)).status, 400);
  ASSERT_EQ(
      Post("/v1/solve_joints", ToJson(testing::StraightArmJointsRequest()))
          .status,
      200);
  v1::SolveJointsRequest bad_joints = testing::StraightArmJointsRequest();
  bad_joints.set_weight(2);
  ASSERT_EQ(Post("/v1/solve_joints", ToJson(bad_joints)).status, 400);
  ASSERT_EQ(Post("/v1/solve_joints:batch",
                 ToJson(testing::SpreadSolveJointsBatch(4, false)))
                .status,
            200);
  int status = 0;
  const testing::Samples samples =
      testing::ScrapeMetrics(server_->metrics_address(), &status);
  ASSERT_EQ(status, 200);
  // Each call is counted under its http_* method, gRPC's own are untouched.
  const std::pair<std::string, double> expected_samples[] = {
      {R"(ik_rpc_requests_total{code="ok",method="http_solve"})", 3},
      {R"(ik_rpc_requests_total{code="invalid_argument",method="http_solve"})",
       1},
      {R"(ik_rpc_requests_total{code="ok",method="http_solve_batch"})", 1},
      {R"(ik_rpc_duration_seconds_count{method="http_solve"})", 4},
      {R"(ik_rpc_in_flight{method="http_solve"})", 0},
      {R"(ik_rpc_requests_total{code="ok",method="http_solve3"})", 2},
      {R"(ik_rpc_requests_total{code="invalid_argument",method="http_solve3"})",
       1},
      {R"(ik_rpc_requests_total{code="ok",method="http_solve3_batch"})", 1},
      {R"(ik_rpc_requests_total{code="invalid_argument",method="http_solve3_batch"})",
       1},
      {R"(ik_rpc_duration_seconds_count{method="http_solve3"})", 3},
      {R"(ik_rpc_in_flight{method="http_solve3_batch"})", 0},
      {R"(ik_rpc_requests_total{code="ok",method="http_solve_joints"})", 1},
      {R"(ik_rpc_requests_total{code="invalid_argument",method="http_solve_joints"})",
       1},
      {R"(ik_rpc_requests_total{code="ok",method="http_solve_joints_batch"})",
       1},
      {R"(ik_rpc_in_flight{method="http_solve_joints_batch"})", 0},
      {R"(ik_rpc_requests_total{code="ok",method="solve_joints"})", 0},
      {R"(ik_rpc_requests_total{code="ok",method="solve"})", 0},
      {R"(ik_rpc_requests_total{code="ok",method="solve3"})", 0},
      {R"(ik_rpc_requests_total{code="ok",method="solve3_batch"})", 0},
  };
  for (const auto& [series, value] : expected_samples) {
    EXPECT_EQ(testing::SampleValue(samples, series), value) << series;
  }
  // Targets solved: 3 + 5 planar, 2 + 7 spatial, 1 + 4 chains.
  double solves = 0;
  for (const char* outcome : {"reached", "reached_singular", "too_far",
                              "too_close", "target_at_root", "limited"}) {
    solves += testing::SampleValue(
        samples, std::string(R"(ik_solves_total{outcome=")") + outcome + "\"}");
  }
  EXPECT_EQ(solves, 22);
  EXPECT_EQ(testing::SampleValue(samples, "ik_batch_targets_count"), 3);
  EXPECT_EQ(testing::SampleValue(samples, "ik_batch_targets_sum"), 16);
  const std::string body =
      testing::HttpGet(server_->metrics_address(), "/metrics", &status);
  const auto lint = testing::RunProcess({kPromtool, "check", "metrics"}, body);
  EXPECT_EQ(lint.exit_code, 0) << lint.stdout_text << lint.stderr_text;
  EXPECT_EQ(lint.stdout_text + lint.stderr_text, "");
}

// A taken HTTP address is an error like a taken gRPC one
// (IkdServerTest.AddressInUseIsAnError); an empty one turns the gateway off.
TEST(HttpGatewayStartTest, EmptyAddressDisables) {
  ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.metrics_listen = "";
  options.http_listen = "";
  absl::StatusOr<std::unique_ptr<IkdServer>> server = IkdServer::Start(options);
  ASSERT_TRUE(server.ok()) << server.status();
  EXPECT_EQ((*server)->http_address(), "");
}

TEST(IkdHttpFlagTest, StartupLineNamesTheHttpAddress) {
  testing::IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  EXPECT_THAT(ikd.http_address(), StartsWith("127.0.0.1:"));
  EXPECT_THAT(ikd.stderr_text(), HasSubstr(" http=" + ikd.http_address()));
  int status = 0;
  EXPECT_EQ(testing::HttpGet(ikd.http_address(), "/healthz", &status),
            "{\"status\":\"SERVING\"}\n");
  EXPECT_EQ(status, 200);

  testing::IkdProcess off({"--http-listen", ""});
  ASSERT_TRUE(off.ok()) << off.stderr_text();
  EXPECT_EQ(off.http_address(), "");
  EXPECT_THAT(off.stderr_text(), HasSubstr(" http=off"));

  const auto help =
      testing::RunProcess({testing::BinaryPath("server/ikd"), "--help"});
  EXPECT_THAT(help.stdout_text, HasSubstr("--http-listen TEXT=127.0.0.1:8080"));
}

}  // namespace
}  // namespace ik::server
