// The HTTP/JSON gateway (server/http_gateway.h) against a real in-process
// ikd on ephemeral loopback ports, over plain HTTP sockets: JSON answers equal
// the gRPC answers, every bad-input row gets its HTTP status and the gRPC
// message, limits, draining, /healthz, static files, metrics; and the ikd
// binary's --http-listen flag and startup line.
#include "server/http_gateway.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/ikd_server.h"
#include "tests/process_util.h"

namespace ik::server {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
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
ErrorBody ParseError(const std::string& body) {
  google::protobuf::Struct error;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(body, &error).ok())
      << body;
  EXPECT_EQ(error.fields_size(), 2) << body;
  return {error.fields().contains("code")
              ? error.fields().at("code").string_value()
              : "",
          error.fields().contains("message")
              ? error.fields().at("message").string_value()
              : ""};
}

std::string ReadSourceFile(const std::string& relative) {
  std::ifstream in(std::string(IK_SOURCE_DIR) + "/" + relative,
                   std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

v1::SolveRequest MakeRequest(double x, double y) {
  v1::SolveRequest request;
  request.mutable_limb()->mutable_root()->set_x(1.5);
  request.mutable_limb()->mutable_root()->set_y(-2);
  request.mutable_limb()->set_upper_length(104);
  request.mutable_limb()->set_lower_length(185);
  request.mutable_target()->set_x(x);
  request.mutable_target()->set_y(y);
  request.set_bend(v1::BEND_POSITIVE);
  return request;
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

class HttpGatewayTest : public ::testing::Test {
 protected:
  void SetUp() override { StartServer({}); }

  void StartServer(ServerOptions options) {
    options.listen = "127.0.0.1:0";
    options.metrics_listen = "127.0.0.1:0";
    options.http_listen = "127.0.0.1:0";
    options.grace_period_seconds = 10;
    server_.reset();
    ASSERT_TRUE(IkdServer::Start(options, &server_).ok());
    ASSERT_THAT(server_->http_address(), StartsWith("127.0.0.1:"));
    ASSERT_NE(server_->http_address(), "127.0.0.1:0");
    channel_ = grpc::CreateChannel(server_->grpc_address(),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::IkService::NewStub(channel_);
  }

  static std::unique_ptr<grpc::ClientContext> Context() {
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::seconds(30));
    return context;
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

  std::unique_ptr<IkdServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::IkService::Stub> stub_;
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
      v1::SolveRequest request = MakeRequest(x, y);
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

// Every bad-input row of the API (README "Bad input"): same code and message
// over HTTP as over gRPC, with the code's HTTP status.
TEST_F(HttpGatewayTest, BadSolveInputGetsTheGrpcCodeAndMessage) {
  struct Case {
    void (*mutate)(v1::SolveRequest*);
    std::string message;
  };
  const Case cases[] = {
      {[](v1::SolveRequest* r) { r->mutable_limb()->set_upper_length(-1); },
       "limb.upper_length must be finite and > 0 (at most 1e+300), got -1"},
      {[](v1::SolveRequest* r) { r->mutable_limb()->set_lower_length(0); },
       "limb.lower_length must be finite and > 0 (at most 1e+300), got 0"},
      {[](v1::SolveRequest* r) { r->mutable_target()->set_y(kNaN); },
       "target.y must be finite with magnitude <= 1e+300, got nan"},
      {[](v1::SolveRequest* r) {
         r->mutable_limb()->mutable_root()->set_x(-kInf);
       },
       "limb.root.x must be finite with magnitude <= 1e+300, got -inf"},
      {[](v1::SolveRequest* r) { r->set_tolerance(-1e-3); },
       "tolerance must be finite and >= 0 (0 = default, at most 1e+300), got "
       "-0.001"},
      {[](v1::SolveRequest* r) { r->set_bend(static_cast<v1::Bend>(7)); },
       "bend must be BEND_UNSPECIFIED, BEND_POSITIVE or BEND_NEGATIVE, got 7"},
  };
  for (const Case& c : cases) {
    v1::SolveRequest request = MakeRequest(100, 50);
    c.mutate(&request);
    v1::SolveResponse response;
    const grpc::Status grpc_status =
        stub_->Solve(Context().get(), request, &response);
    EXPECT_EQ(grpc_status.error_message(), c.message);
    // NaN and infinities travel as the JSON strings "NaN", "-Infinity".
    const testing::HttpResponse http = Post("/v1/solve", ToJson(request));
    ExpectSameError(http, grpc_status, 400);
  }
}

TEST_F(HttpGatewayTest, BadBatchInputGetsTheGrpcCodeAndMessage) {
  v1::SolveBatchRequest infinite = MakeBatch(10);
  infinite.set_target_x(7, kInf);
  v1::SolveBatchRequest unequal = MakeBatch(10);
  unequal.add_target_y(3);
  const std::pair<v1::SolveBatchRequest, std::string> cases[] = {
      {infinite,
       "target_x[7] must be finite with magnitude <= 1e+300, got inf"},
      {unequal, "target_x and target_y must have equal lengths, got 10 and 11"},
  };
  for (const auto& [batch, message] : cases) {
    v1::SolveBatchResponse response;
    const grpc::Status grpc_status =
        stub_->SolveBatch(Context().get(), batch, &response);
    EXPECT_EQ(grpc_status.error_message(), message);
    ExpectSameError(Post("/v1/solve:batch", ToJson(batch)), grpc_status, 400);
  }
}

TEST_F(HttpGatewayTest, BatchOverTheLimitIs413) {
  ServerOptions options;
  options.max_batch = 100;
  StartServer(options);
  v1::SolveBatchResponse response;
  const grpc::Status grpc_status =
      stub_->SolveBatch(Context().get(), MakeBatch(101), &response);
  EXPECT_EQ(grpc_status.error_message(),
            "batch of 101 targets exceeds the server's --max-batch of 100");
  ExpectSameError(Post("/v1/solve:batch", ToJson(MakeBatch(101))), grpc_status,
                  413);
  // A body over MaxHttpBodyBytes(100) is refused before it is parsed.
  const std::string huge(MaxHttpBodyBytes(100) + 1, ' ');
  const testing::HttpResponse http = Post("/v1/solve", huge);
  EXPECT_EQ(http.status, 413);
  const ErrorBody error = ParseError(http.body);
  EXPECT_EQ(error.code, "RESOURCE_EXHAUSTED");
  EXPECT_EQ(error.message,
            "request body of " + std::to_string(huge.size()) +
                " bytes exceeds the limit of " +
                std::to_string(MaxHttpBodyBytes(100)) +
                " bytes (set by the server's --max-batch of 100)");
  // At the limit, it is parsed (and this one is not JSON).
  EXPECT_EQ(Post("/v1/solve", std::string(MaxHttpBodyBytes(100), ' ')).status,
            400);
  EXPECT_EQ(Post("/v1/solve:batch", ToJson(MakeBatch(100))).status, 200);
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
      "is POST /v1/solve and POST /v1/solve:batch)\"}\n");
  EXPECT_THAT(ParseError(http.body).message, HasSubstr("/nope"));
  EXPECT_EQ(Post("/v1/solve3x", "{}").status, 404);
  http = testing::HttpRequest(address, "GET", "/v1/solve");
  EXPECT_EQ(http.status, 405);
  EXPECT_EQ(HeaderValue(http, "Allow"), "POST");
  EXPECT_EQ(ParseError(http.body).code, "UNIMPLEMENTED");
  EXPECT_EQ(
      testing::HttpRequest(address, "PUT", "/v1/solve:batch", "{}").status,
      405);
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
  };
  for (const auto& f : files) {
    const testing::HttpResponse http =
        testing::HttpRequest(server_->http_address(), "GET", f.path);
    EXPECT_EQ(http.status, 200) << f.path;
    EXPECT_EQ(HeaderValue(http, "Content-Type"), f.type) << f.path;
    const std::string expected = ReadSourceFile(f.file);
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
  ASSERT_TRUE(stream->Write(MakeRequest(100, 100)));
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
      stub_->Solve(Context().get(), MakeRequest(1, 1), &response);
  EXPECT_EQ(grpc_status.error_code(), grpc::StatusCode::UNAVAILABLE);
  ExpectSameError(Post("/v1/solve", ToJson(MakeRequest(1, 1))), grpc_status,
                  503);
  ExpectSameError(Post("/v1/solve:batch", ToJson(MakeBatch(3))), grpc_status,
                  503);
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
    ASSERT_EQ(Post("/v1/solve", ToJson(MakeRequest(100, 20 * i))).status, 200);
  }
  v1::SolveRequest bad = MakeRequest(1, 1);
  bad.mutable_limb()->set_upper_length(-1);
  ASSERT_EQ(Post("/v1/solve", ToJson(bad)).status, 400);
  ASSERT_EQ(Post("/v1/solve:batch", ToJson(MakeBatch(5))).status, 200);
  int status = 0;
  const testing::Samples samples =
      testing::ScrapeMetrics(server_->metrics_address(), &status);
  ASSERT_EQ(status, 200);
  EXPECT_EQ(
      testing::SampleValue(
          samples, R"(ik_rpc_requests_total{code="ok",method="http_solve"})"),
      3);
  EXPECT_EQ(
      testing::SampleValue(
          samples,
          R"(ik_rpc_requests_total{code="invalid_argument",method="http_solve"})"),
      1);
  EXPECT_EQ(
      testing::SampleValue(
          samples,
          R"(ik_rpc_requests_total{code="ok",method="http_solve_batch"})"),
      1);
  EXPECT_EQ(
      testing::SampleValue(
          samples, R"(ik_rpc_duration_seconds_count{method="http_solve"})"),
      4);
  EXPECT_EQ(
      testing::SampleValue(samples, R"(ik_rpc_in_flight{method="http_solve"})"),
      0);
  EXPECT_EQ(testing::SampleValue(samples, "ik_batch_targets_count"), 1);
  // gRPC's own counters are untouched.
  EXPECT_EQ(testing::SampleValue(
                samples, R"(ik_rpc_requests_total{code="ok",method="solve"})"),
            0);
  const std::string body =
      testing::HttpGet(server_->metrics_address(), "/metrics", &status);
  const auto lint = testing::RunProcess({kPromtool, "check", "metrics"}, body);
  EXPECT_EQ(lint.exit_code, 0) << lint.stdout_text << lint.stderr_text;
  EXPECT_EQ(lint.stdout_text + lint.stderr_text, "");
}

TEST(HttpGatewayStartTest, TakenAddressIsAnErrorAndEmptyDisables) {
  ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.metrics_listen = "";
  options.http_listen = "127.0.0.1:0";
  std::unique_ptr<IkdServer> first;
  ASSERT_TRUE(IkdServer::Start(options, &first).ok());
  options.http_listen = first->http_address();
  std::unique_ptr<IkdServer> second;
  const grpc::Status status = IkdServer::Start(options, &second);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_THAT(status.error_message(),
              HasSubstr("cannot serve HTTP on " + first->http_address()));
  EXPECT_EQ(second, nullptr);
  options.http_listen = "";
  ASSERT_TRUE(IkdServer::Start(options, &second).ok());
  EXPECT_EQ(second->http_address(), "");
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
