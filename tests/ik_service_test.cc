// IkService through a real gRPC server on an ephemeral loopback port, in
// process: answers agree with the solver, bad input gets its code and
// message, health answers.
#include "server/service/ik_service.h"

#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/two_bone_solver.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/ikd_server.h"
#include "tests/bad_input_cases.h"
#include "tests/expected_answers.h"
#include "tests/in_process_service.h"
#include "tests/service_requests.h"

namespace ik::server {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

class IkServiceTest : public testing::InProcessServiceTest {};

// Targets over every outcome of the 104/185 limb rooted at (1.5, -2).
std::vector<std::pair<double, double>> Targets() {
  std::vector<std::pair<double, double>> targets = {
      {1.5, -2}, {290.5, -2}, {1.5, 79}, {1.5, 10}, {400, 300}, {150, 160}};
  for (double x = -320; x <= 320; x += 45) {
    for (double y = -300; y <= 300; y += 55) targets.push_back({x, y});
  }
  return targets;
}

// The limb of testing::FillPlanarLimb, as the solver takes it.
const Limb2 kLimb{{1.5, -2}, 104, 185};

// The solver's answer for target (x, y) with `bend` and no other option: the
// expected answer, built without the service's converters.
Solution2 Expected(double x, double y, Bend bend) {
  return SolveTwoBone(kLimb, {x, y}, {.bend = bend});
}

// A request's bend and the bend ik.proto says it means.
struct BendCase {
  v1::Bend requested;
  Bend solved;
};

constexpr BendCase kBendCases[] = {
    {v1::BEND_UNSPECIFIED, Bend::kPositive},
    {v1::BEND_POSITIVE, Bend::kPositive},
    {v1::BEND_NEGATIVE, Bend::kNegative},
};

TEST_F(IkServiceTest, SolveAgreesWithSolver) {
  std::set<int> outcomes;
  for (const BendCase& bend : kBendCases) {
    for (auto [x, y] : Targets()) {
      const v1::SolveRequest request =
          testing::PlanarRequest(x, y, bend.requested);
      v1::SolveResponse response;
      ASSERT_TRUE(Solve(request, &response).ok());
      EXPECT_TRUE(testing::SameAnswer(response, Expected(x, y, bend.solved)))
          << "target (" << x << ", " << y << ") bend "
          << v1::Bend_Name(bend.requested);
      outcomes.insert(response.outcome());
    }
  }
  EXPECT_EQ(outcomes.size(), 5u) << "targets should cover every outcome";
}

// The 104/185/225 triangle by hand: the elbow projects onto the root-target
// line at (104^2 + 225^2 - 185^2) / (2 * 225) = 60.48, at a height of
// sqrt(104^2 - 60.48^2) = 84.60596669266299; the angles to four decimals.
TEST_F(IkServiceTest, ClassicTriangleOverTheWire) {
  constexpr double kAngleTolerance = 5e-5;  // radians; four-decimal values
  constexpr double kPositionTolerance = 1e-12 * 225;
  constexpr double kElbowX = 60.48;
  constexpr double kElbowHeight = 84.60596669266299;
  v1::SolveRequest request = testing::PlanarRequest(225, 0, v1::BEND_POSITIVE);
  request.mutable_limb()->mutable_root()->Clear();
  v1::SolveResponse response;
  ASSERT_TRUE(Solve(request, &response).ok());
  EXPECT_EQ(response.outcome(), v1::REACHED);
  EXPECT_NEAR(response.pose().shoulder_angle(), -0.9502, kAngleTolerance);
  EXPECT_NEAR(M_PI - response.pose().elbow_angle(), 1.7164, kAngleTolerance);
  EXPECT_NEAR(response.pose().elbow().x(), kElbowX, kPositionTolerance);
  EXPECT_NEAR(response.pose().elbow().y(), -kElbowHeight, kPositionTolerance);
  EXPECT_NEAR(response.pose().end().x(), 225, kPositionTolerance);
  EXPECT_NEAR(response.pose().end().y(), 0, kPositionTolerance);
  EXPECT_NEAR(response.miss_distance(), 0, kPositionTolerance);
  ASSERT_TRUE(response.has_other_pose());
  EXPECT_NEAR(response.other_pose().shoulder_angle(), 0.9502, kAngleTolerance);
  EXPECT_NEAR(response.other_pose().elbow_angle(),
              -response.pose().elbow_angle(), kAngleTolerance);
  EXPECT_NEAR(response.other_pose().elbow().x(), kElbowX, kPositionTolerance);
  EXPECT_NEAR(response.other_pose().elbow().y(), kElbowHeight,
              kPositionTolerance);
  EXPECT_EQ(response.stretch_factor(), 1.0);
  EXPECT_EQ(response.soften_distance(), 0.0);
}

v1::SolveBatchRequest MakeBatch(std::size_t n, v1::Bend bend) {
  v1::SolveBatchRequest batch;
  testing::FillPlanarLimb(batch.mutable_limb());
  batch.set_bend(bend);
  const auto targets = Targets();
  for (std::size_t i = 0; i < n; ++i) {
    const auto [x, y] = targets[i % targets.size()];
    batch.add_target_x(x + 0.001 * static_cast<double>(i / targets.size()));
    batch.add_target_y(y);
  }
  return batch;
}

// SolveBatch runs the vectorised kernel, which agrees with the scalar Solve to
// rounding (solver/batch_kernel_test.cc); over the wire, outcomes are equal
// and values within kBatchAgreement of the limb's span.
constexpr double kBatchAgreement = 1e-12;

// `response` answers every target of `batch` (made by MakeBatch with the bend
// that means `bend`) as the scalar solver does.
void ExpectBatchMatchesSolve(const v1::SolveBatchRequest& batch, Bend bend,
                             const v1::SolveBatchResponse& response) {
  const double span = 1.5 + 2 + 104 + 185;
  ASSERT_EQ(response.outcome_size(), batch.target_x_size());
  ASSERT_EQ(response.end_y_size(), batch.target_x_size());
  for (int i = 0; i < batch.target_x_size(); ++i) {
    const Solution2 expected =
        Expected(batch.target_x(i), batch.target_y(i), bend);
    ASSERT_EQ(response.outcome(i), testing::ProtoOutcome(expected.outcome))
        << i;
    ASSERT_NEAR(response.shoulder_angle(i), expected.pose.shoulder_angle_rad,
                kBatchAgreement * M_PI);
    ASSERT_NEAR(response.elbow_angle(i), expected.pose.elbow_angle_rad,
                kBatchAgreement * M_PI);
    ASSERT_NEAR(response.miss_distance(i), expected.miss_distance,
                kBatchAgreement * span);
    ASSERT_NEAR(response.end_x(i), expected.pose.end.x, kBatchAgreement * span);
    ASSERT_NEAR(response.end_y(i), expected.pose.end.y, kBatchAgreement * span);
  }
}

TEST_F(IkServiceTest, SolveBatchAgreesWithSolveInline) {
  for (const BendCase& bend : kBendCases) {
    const v1::SolveBatchRequest batch = MakeBatch(200, bend.requested);
    v1::SolveBatchResponse response;
    ASSERT_TRUE(stub_->SolveBatch(Context().get(), batch, &response).ok());
    ExpectBatchMatchesSolve(batch, bend.solved, response);
  }
}

TEST_F(IkServiceTest, LargeSolveBatchRunsOnWorkersAndAgrees) {
  const v1::SolveBatchRequest batch =
      MakeBatch(3 * kInlineBatchLimit + 7, v1::BEND_POSITIVE);
  v1::SolveBatchResponse response;
  ASSERT_TRUE(stub_->SolveBatch(Context().get(), batch, &response).ok());
  ExpectBatchMatchesSolve(batch, Bend::kPositive, response);
}

TEST_F(IkServiceTest, EmptyBatchIsAnEmptyAnswer) {
  v1::SolveBatchRequest batch = MakeBatch(0, v1::BEND_POSITIVE);
  v1::SolveBatchResponse response;
  ASSERT_TRUE(stub_->SolveBatch(Context().get(), batch, &response).ok());
  EXPECT_EQ(response.outcome_size(), 0);
}

// answer_fields: only the asked arrays come back, each equal to the full
// answer's; outcome always does. Inline and on the workers, with stretch and
// soften for their own arrays.
TEST_F(IkServiceTest, AnswerFieldsFillOnlyTheAskedArrays) {
  using Fields = std::vector<v1::BatchAnswerField>;
  const struct {
    Fields fields;
    std::set<std::string> arrays;
  } cases[] = {
      {{v1::BATCH_ANSWER_FIELD_ANGLES}, {"shoulder_angle", "elbow_angle"}},
      {{v1::BATCH_ANSWER_FIELD_OUTCOME}, {}},
      {{v1::BATCH_ANSWER_FIELD_END, v1::BATCH_ANSWER_FIELD_MISS_DISTANCE},
       {"end_x", "end_y", "miss_distance"}},
      {{v1::BATCH_ANSWER_FIELD_MISS_DISTANCE}, {"miss_distance"}},
      {{v1::BATCH_ANSWER_FIELD_ANGLES, v1::BATCH_ANSWER_FIELD_OUTCOME,
        v1::BATCH_ANSWER_FIELD_ANGLES},
       {"shoulder_angle", "elbow_angle"}},
      {{v1::BATCH_ANSWER_FIELD_STRETCH_FACTOR}, {"stretch_factor"}},
      {{v1::BATCH_ANSWER_FIELD_SOFTEN_DISTANCE, v1::BATCH_ANSWER_FIELD_END},
       {"soften_distance", "end_x", "end_y"}},
  };
  for (const std::size_t n : {std::size_t{200}, 3 * kInlineBatchLimit + 7}) {
    for (int shaping = 0; shaping < 3; ++shaping) {
      v1::SolveBatchRequest batch = MakeBatch(n, v1::BEND_NEGATIVE);
      if (shaping == 1) {
        batch.mutable_stretch()->set_enabled(true);
        batch.mutable_stretch()->set_max_ratio(1.2);
      }
      if (shaping == 2) batch.set_soften(0.1);
      v1::SolveBatchResponse full;
      ASSERT_TRUE(stub_->SolveBatch(Context().get(), batch, &full).ok());
      for (const auto& c : cases) {
        SCOPED_TRACE("n " + std::to_string(n) + " shaping " +
                     std::to_string(shaping) + " fields " +
                     std::to_string(c.fields.size()) + " first " +
                     v1::BatchAnswerField_Name(c.fields[0]));
        v1::SolveBatchRequest asked = batch;
        for (const v1::BatchAnswerField field : c.fields) {
          asked.add_answer_fields(field);
        }
        v1::SolveBatchResponse part;
        ASSERT_TRUE(stub_->SolveBatch(Context().get(), asked, &part).ok());
        std::set<std::string> arrays = c.arrays;
        // Asked for, but only there when the request enables them.
        if (shaping != 1) arrays.erase("stretch_factor");
        if (shaping != 2) arrays.erase("soften_distance");
        testing::ExpectOnlyAskedArrays(full, part, arrays);
      }
    }
  }
}

TEST_F(IkServiceTest, BadAnswerFieldsAreInvalidArgumentNamingTheIndex) {
  const struct {
    int value;
    std::string message;
  } cases[] = {
      {v1::BATCH_ANSWER_FIELD_UNSPECIFIED,
       "got BATCH_ANSWER_FIELD_UNSPECIFIED (0)"},
      {99, "got 99"},
      {-1, "got -1"},
      {v1::BATCH_ANSWER_FIELD_ELBOW, "got BATCH_ANSWER_FIELD_ELBOW (4)"},
  };
  for (const auto& c : cases) {
    v1::SolveBatchRequest batch = MakeBatch(10, v1::BEND_POSITIVE);
    batch.add_answer_fields(v1::BATCH_ANSWER_FIELD_ANGLES);
    batch.mutable_answer_fields()->Add(c.value);
    v1::SolveBatchResponse response;
    const grpc::Status status =
        stub_->SolveBatch(Context().get(), batch, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << c.value;
    EXPECT_THAT(status.error_message(), HasSubstr("answer_fields[1] must be"));
    EXPECT_THAT(status.error_message(), HasSubstr(c.message));
    EXPECT_THAT(status.error_message(), Not(HasSubstr("_ELBOW,")));
  }
}

TEST_F(IkServiceTest, SolveStreamAnswersEachRequestInOrder) {
  auto context = Context();
  auto stream = stub_->SolveStream(context.get());
  const auto targets = Targets();
  for (auto [x, y] : targets) {
    const v1::SolveRequest request =
        testing::PlanarRequest(x, y, v1::BEND_NEGATIVE);
    ASSERT_TRUE(stream->Write(request));
    v1::SolveResponse response;
    ASSERT_TRUE(stream->Read(&response));
    EXPECT_TRUE(testing::SameAnswer(response, Expected(x, y, Bend::kNegative)))
        << "target (" << x << ", " << y << ")";
  }
  stream->WritesDone();
  v1::SolveResponse extra;
  EXPECT_FALSE(stream->Read(&extra));
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(IkServiceTest, BadStreamMessageEndsStreamNamingItsIndex) {
  auto context = Context();
  auto stream = stub_->SolveStream(context.get());
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(
        stream->Write(testing::PlanarRequest(100, 100, v1::BEND_POSITIVE)));
    v1::SolveResponse response;
    ASSERT_TRUE(stream->Read(&response));
  }
  v1::SolveRequest bad = testing::PlanarRequest(100, 100, v1::BEND_POSITIVE);
  bad.mutable_limb()->set_upper_length(-1);
  stream->Write(bad);
  v1::SolveResponse response;
  EXPECT_FALSE(stream->Read(&response));
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "request[2]: limb.upper_length must be finite and > 0 (at most "
            "1e+300), got -1");
  // The server lives on.
  v1::SolveResponse after;
  EXPECT_TRUE(
      Solve(testing::PlanarRequest(100, 100, v1::BEND_POSITIVE), &after).ok());
}

// The API's bad-input rows (tests/bad_input_cases.h), over gRPC.
TEST_F(IkServiceTest, BadSolveFieldsAreInvalidArgument) {
  ExpectBadInputRows(testing::BadSolveCases(), &v1::IkService::Stub::Solve);
}

TEST_F(IkServiceTest, BadBatchFieldsNameTheIndex) {
  ExpectBadInputRows(testing::BadSolveBatchCases(),
                     &v1::IkService::Stub::SolveBatch);
}

TEST_F(IkServiceTest, OverLimitBatchIsResourceExhausted) {
  ServerOptions options;
  options.max_batch = 100;
  StartServer(options);
  v1::SolveBatchResponse response;
  grpc::Status status = stub_->SolveBatch(
      Context().get(), MakeBatch(101, v1::BEND_POSITIVE), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message(),
            "batch of 101 targets exceeds the server's --max-batch of 100");
  // Far over the limit, the message-size limit refuses it before the handler.
  status = stub_->SolveBatch(Context().get(),
                             MakeBatch(10000, v1::BEND_POSITIVE), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(stub_
                  ->SolveBatch(Context().get(),
                               MakeBatch(100, v1::BEND_POSITIVE), &response)
                  .ok());
}

TEST_F(IkServiceTest, ExpiredDeadlineIsNotComputed) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() -
                       std::chrono::seconds(1));
  v1::SolveResponse response;
  const grpc::Status status = stub_->Solve(
      &context, testing::PlanarRequest(1, 1, v1::BEND_POSITIVE), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

TEST_F(IkServiceTest, HealthIsServingForBothNames) {
  auto health = grpc::health::v1::Health::NewStub(channel_);
  for (const char* service : {"", "ik.v1.IkService"}) {
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    ASSERT_TRUE(health->Check(Context().get(), request, &response).ok());
    EXPECT_EQ(response.status(),
              grpc::health::v1::HealthCheckResponse::SERVING);
  }
  grpc::health::v1::HealthCheckRequest request;
  request.set_service("no.such.Service");
  grpc::health::v1::HealthCheckResponse response;
  EXPECT_EQ(health->Check(Context().get(), request, &response).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(IkServiceTest, ShutdownFlipsHealthAndRefusesNewCalls) {
  using grpc::health::v1::HealthCheckResponse;
  auto health = grpc::health::v1::Health::NewStub(channel_);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service("ik.v1.IkService");
  auto watch_context = Context();
  auto watch = health->Watch(watch_context.get(), request);
  HealthCheckResponse status;
  ASSERT_TRUE(watch->Read(&status));
  EXPECT_EQ(status.status(), HealthCheckResponse::SERVING);
  // A watcher reads as the statuses come, as health checkers do, until ikd
  // ends the stream.
  std::vector<HealthCheckResponse::ServingStatus> seen;
  std::thread watcher([&] {
    HealthCheckResponse next;
    while (watch->Read(&next)) seen.push_back(next.status());
  });
  server_->Shutdown();
  watcher.join();
  // It was told NOT_SERVING (last) before ikd ended the stream itself.
  EXPECT_THAT(seen, ::testing::ElementsAre(HealthCheckResponse::NOT_SERVING));
  const grpc::Status end = watch->Finish();
  EXPECT_EQ(end.error_code(), grpc::StatusCode::UNAVAILABLE)
      << end.error_message();
  v1::SolveResponse response;
  EXPECT_EQ(Solve(testing::PlanarRequest(1, 1, v1::BEND_POSITIVE), &response)
                .error_code(),
            grpc::StatusCode::UNAVAILABLE);
}

// A second server on a port the first holds, gRPC or HTTP: UNAVAILABLE,
// naming the address.
TEST(IkdServerTest, AddressInUseIsAnError) {
  ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.metrics_listen = "";
  options.http_listen = "127.0.0.1:0";
  absl::StatusOr<std::unique_ptr<IkdServer>> first = IkdServer::Start(options);
  ASSERT_TRUE(first.ok()) << first.status();
  const struct {
    std::string ServerOptions::*listener;
    std::string taken;
    std::string message;
  } cases[] = {
      {&ServerOptions::listen, (*first)->grpc_address(),
       (*first)->grpc_address()},
      {&ServerOptions::http_listen, (*first)->http_address(),
       "cannot serve HTTP on " + (*first)->http_address()},
  };
  for (const auto& c : cases) {
    ServerOptions second_options = options;
    second_options.*c.listener = c.taken;
    absl::StatusOr<std::unique_ptr<IkdServer>> second =
        IkdServer::Start(second_options);
    EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable)
        << c.taken;
    EXPECT_THAT(std::string(second.status().message()), HasSubstr(c.message));
  }
}

}  // namespace
}  // namespace ik::server
