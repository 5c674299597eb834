// IkService with joint limits, stretch and soften, through a real gRPC server
// on an ephemeral loopback port, in process: answers equal the solver's for
// Solve, SolveBatch and SolveStream; a bad field mid-stream names its index
// (the bad-input rows themselves are tests/bad_input_cases.h's); LIMITED
// answers are counted in ik_solves_total{outcome="limited"}.
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/two_bone_solver.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/ikd_server.h"
#include "tests/expected_answers.h"
#include "tests/in_process_service.h"
#include "tests/process_util.h"
#include "tests/service_requests.h"

namespace ik::server {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class IkServiceLimitsTest : public testing::InProcessServiceTest {
 protected:
  void SetUp() override { StartServer({}, /*metrics=*/true); }
};

// Targets over every outcome of the 104/185 limb rooted at (1.5, -2), and
// beyond reach up to twice its length (for stretch and soften).
std::vector<std::pair<double, double>> Targets() {
  std::vector<std::pair<double, double>> targets = {
      {1.5, -2}, {290.5, -2}, {1.5, 79}, {1.5, 10}, {400, 300}, {150, 160}};
  for (double x = -560; x <= 560; x += 70) {
    for (double y = -540; y <= 540; y += 90) targets.push_back({x, y});
  }
  return targets;
}

// The limb of testing::FillPlanarLimb, as the solver takes it.
const Limb2 kLimb{{1.5, -2}, 104, 185};

// The request options under test (limits, stretch, soften and one without),
// written as the solver takes them: Apply puts them in a request field by
// field, and the expected answer is the solver's with these options, so the
// service's conversion of them is under test.
struct Shaping {
  std::string name;
  SolveOptions options;
};

std::vector<Shaping> Shapings() {
  return {
      {"limits",
       {.limits = JointLimits{.shoulder_min_rad = -1.0,
                              .shoulder_max_rad = 2.0,
                              .elbow_min_rad = -0.5,
                              .elbow_max_rad = 1.5}}},
      {"stretch", {.stretch = {.enabled = true, .max_ratio = 1.6}}},
      {"soften", {.soften = 0.3}},
  };
}

template <typename Request>
void Apply(const Shaping& shaping, Request* request) {
  if (const std::optional<JointLimits>& limits = shaping.options.limits) {
    request->mutable_limits()->set_shoulder_min(limits->shoulder_min_rad);
    request->mutable_limits()->set_shoulder_max(limits->shoulder_max_rad);
    request->mutable_limits()->set_elbow_min(limits->elbow_min_rad);
    request->mutable_limits()->set_elbow_max(limits->elbow_max_rad);
  }
  if (shaping.options.stretch.enabled) {
    request->mutable_stretch()->set_enabled(true);
    request->mutable_stretch()->set_max_ratio(
        shaping.options.stretch.max_ratio);
  }
  request->set_soften(shaping.options.soften);
}

v1::SolveRequest MakeRequest(double x, double y, const Shaping& shaping) {
  v1::SolveRequest request;
  testing::FillPlanarLimb(request.mutable_limb());
  request.mutable_target()->set_x(x);
  request.mutable_target()->set_y(y);
  Apply(shaping, &request);
  return request;
}

// The solver's answer for target (x, y) with the shaping's options.
Solution2 Expected(double x, double y, const Shaping& shaping) {
  return SolveTwoBone(kLimb, {x, y}, shaping.options);
}

TEST_F(IkServiceLimitsTest, SolveAgreesWithTheSolver) {
  for (const Shaping& shaping : Shapings()) {
    std::set<int> outcomes;
    bool stretched = false, softened = false;
    for (auto [x, y] : Targets()) {
      const v1::SolveRequest request = MakeRequest(x, y, shaping);
      v1::SolveResponse response;
      ASSERT_TRUE(Solve(request, &response).ok()) << shaping.name;
      EXPECT_TRUE(testing::SameAnswer(response, Expected(x, y, shaping)))
          << shaping.name << " target (" << x << ", " << y << ")";
      outcomes.insert(response.outcome());
      stretched |= response.stretch_factor() > 1.0;
      softened |= response.soften_distance() > 0.0;
    }
    if (shaping.options.limits) {
      EXPECT_TRUE(outcomes.count(v1::LIMITED)) << shaping.name;
    }
    EXPECT_EQ(stretched, shaping.options.stretch.enabled) << shaping.name;
    EXPECT_EQ(softened, shaping.options.soften > 0) << shaping.name;
  }
}

TEST_F(IkServiceLimitsTest, SolveBatchAgreesWithTheSolver) {
  for (const Shaping& shaping : Shapings()) {
    v1::SolveBatchRequest batch;
    testing::FillPlanarLimb(batch.mutable_limb());
    for (auto [x, y] : Targets()) {
      batch.add_target_x(x);
      batch.add_target_y(y);
    }
    Apply(shaping, &batch);
    v1::SolveBatchResponse response;
    ASSERT_TRUE(SolveBatch(batch, &response).ok()) << shaping.name;
    const int n = batch.target_x_size();
    ASSERT_EQ(response.outcome_size(), n);
    // The optional arrays only when the request enables them.
    const bool stretch = shaping.options.stretch.enabled;
    const bool soften = shaping.options.soften > 0;
    EXPECT_EQ(response.stretch_factor_size(), stretch ? n : 0);
    EXPECT_EQ(response.soften_distance_size(), soften ? n : 0);
    for (int i = 0; i < n; ++i) {
      // With any option on, the batch is the scalar solver per target.
      const Solution2 expected =
          Expected(batch.target_x(i), batch.target_y(i), shaping);
      ASSERT_EQ(response.outcome(i), testing::ProtoOutcome(expected.outcome))
          << i;
      EXPECT_EQ(response.shoulder_angle(i), expected.pose.shoulder_angle_rad);
      EXPECT_EQ(response.elbow_angle(i), expected.pose.elbow_angle_rad);
      EXPECT_EQ(response.miss_distance(i), expected.miss_distance);
      EXPECT_EQ(response.end_x(i), expected.pose.end.x);
      EXPECT_EQ(response.end_y(i), expected.pose.end.y);
      if (stretch) {
        EXPECT_EQ(response.stretch_factor(i), expected.stretch_factor);
      }
      if (soften) {
        EXPECT_EQ(response.soften_distance(i), expected.soften_distance);
      }
    }
  }
}

TEST_F(IkServiceLimitsTest, PlainBatchHasNoOptionalArrays) {
  v1::SolveBatchRequest batch;
  testing::FillPlanarLimb(batch.mutable_limb());
  batch.add_target_x(500);
  batch.add_target_y(0);
  batch.mutable_stretch()->set_max_ratio(3);  // disabled: ignored
  v1::SolveBatchResponse response;
  ASSERT_TRUE(SolveBatch(batch, &response).ok());
  EXPECT_EQ(response.outcome(0), v1::TOO_FAR);
  EXPECT_EQ(response.stretch_factor_size(), 0);
  EXPECT_EQ(response.soften_distance_size(), 0);
}

TEST_F(IkServiceLimitsTest, SolveStreamAgreesWithTheSolver) {
  auto context = Context();
  auto stream = stub_->SolveStream(context.get());
  for (const Shaping& shaping : Shapings()) {
    for (auto [x, y] : Targets()) {
      const v1::SolveRequest request = MakeRequest(x, y, shaping);
      ASSERT_TRUE(stream->Write(request));
      v1::SolveResponse response;
      ASSERT_TRUE(stream->Read(&response));
      EXPECT_TRUE(testing::SameAnswer(response, Expected(x, y, shaping)))
          << shaping.name << " target (" << x << ", " << y << ")";
    }
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(IkServiceLimitsTest, BadStreamMessageNamesItsIndex) {
  auto context = Context();
  auto stream = stub_->SolveStream(context.get());
  ASSERT_TRUE(stream->Write(MakeRequest(100, 100, Shapings()[0])));
  v1::SolveResponse response;
  ASSERT_TRUE(stream->Read(&response));
  v1::SolveRequest bad = MakeRequest(100, 100, {});
  bad.set_soften(2);
  stream->Write(bad);
  EXPECT_FALSE(stream->Read(&response));
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "request[1]: soften must be in [0, 1], got 2");
}

TEST_F(IkServiceLimitsTest, ValidEdgeValuesAreAccepted) {
  // Bounds of exactly +-pi, a point box, max_ratio 1, soften 1, a disabled
  // stretch with a nonsense max_ratio.
  v1::SolveRequest request = MakeRequest(100, 100, {});
  request.mutable_limits()->set_shoulder_min(-M_PI);
  request.mutable_limits()->set_shoulder_max(M_PI);
  request.mutable_limits()->set_elbow_min(0.5);
  request.mutable_limits()->set_elbow_max(0.5);
  v1::SolveResponse response;
  EXPECT_TRUE(Solve(request, &response).ok());
  request = MakeRequest(100, 100, {});
  request.mutable_stretch()->set_enabled(true);
  request.mutable_stretch()->set_max_ratio(1);
  EXPECT_TRUE(Solve(request, &response).ok());
  request = MakeRequest(100, 100, {});
  request.set_soften(1);
  EXPECT_TRUE(Solve(request, &response).ok());
  request = MakeRequest(100, 100, {});
  request.mutable_stretch()->set_max_ratio(kNaN);
  request.set_soften(0.5);
  EXPECT_TRUE(Solve(request, &response).ok());
}

TEST_F(IkServiceLimitsTest, LimitedIsCountedInTheOutcomeMetric) {
  const std::string key = R"(ik_solves_total{outcome="limited"})";
  ASSERT_FALSE(server_->metrics_address().empty());
  const double before = testing::SampleValue(
      testing::ScrapeMetrics(server_->metrics_address()), key);
  // Elbow forbidden to bend: every target but the stretched ones is LIMITED.
  const Shaping straight{"straight",
                         {.limits = JointLimits{.shoulder_min_rad = -M_PI,
                                                .shoulder_max_rad = M_PI,
                                                .elbow_min_rad = -0.1,
                                                .elbow_max_rad = 0.1}}};
  v1::SolveResponse response;
  ASSERT_TRUE(Solve(MakeRequest(100, 100, straight), &response).ok());
  ASSERT_EQ(response.outcome(), v1::LIMITED);
  v1::SolveBatchRequest batch;
  testing::FillPlanarLimb(batch.mutable_limb());
  for (double x : {50.0, 60.0, 70.0}) {
    batch.add_target_x(x);
    batch.add_target_y(10);
  }
  Apply(straight, &batch);
  v1::SolveBatchResponse batch_response;
  ASSERT_TRUE(SolveBatch(batch, &batch_response).ok());
  for (int outcome : batch_response.outcome()) EXPECT_EQ(outcome, v1::LIMITED);
  const double after = testing::SampleValue(
      testing::ScrapeMetrics(server_->metrics_address()), key);
  EXPECT_EQ(after - before, 4);
}

}  // namespace
}  // namespace ik::server
