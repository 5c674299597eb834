// IkService with joint limits, stretch and soften, through a real gRPC server
// on an ephemeral loopback port, in process: answers equal the solver's for
// Solve, SolveBatch and SolveStream; a bad field mid-stream names its index
// (the bad-input rows themselves are tests/bad_input_cases.h's); LIMITED
// answers are counted in ik_solves_total{outcome="limited"}.
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/two_bone_solver.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/ikd_server.h"
#include "server/service/proto_convert.h"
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

// The request options under test: limits, stretch, soften and one without.
struct Shaping {
  std::string name;
  std::function<void(v1::JointLimits*)> limits;  // null = unset
  bool stretch = false;
  double max_ratio = 0;
  double soften = 0;
};

std::vector<Shaping> Shapings() {
  return {
      {"limits",
       [](v1::JointLimits* l) {
         l->set_shoulder_min(-1.0);
         l->set_shoulder_max(2.0);
         l->set_elbow_min(-0.5);
         l->set_elbow_max(1.5);
       }},
      {"stretch", nullptr, true, 1.6},
      {"soften", nullptr, false, 0, 0.3},
  };
}

template <typename Request>
void Apply(const Shaping& shaping, Request* request) {
  if (shaping.limits) shaping.limits(request->mutable_limits());
  if (shaping.stretch) {
    request->mutable_stretch()->set_enabled(true);
    request->mutable_stretch()->set_max_ratio(shaping.max_ratio);
  }
  request->set_soften(shaping.soften);
}

v1::SolveRequest MakeRequest(double x, double y, const Shaping& shaping) {
  v1::SolveRequest request;
  testing::FillPlanarLimb(request.mutable_limb());
  request.mutable_target()->set_x(x);
  request.mutable_target()->set_y(y);
  Apply(shaping, &request);
  return request;
}

Solution2 Expected(const v1::SolveRequest& request) {
  return SolveTwoBone(ToDomain(request.limb()), ToDomain(request.target()),
                      ToSolveOptions(request));
}

void ExpectSameAnswer(const v1::SolveResponse& response,
                      const Solution2& expected) {
  EXPECT_EQ(response.outcome(), static_cast<int>(expected.outcome));
  EXPECT_EQ(response.pose().shoulder_angle(), expected.pose.shoulder_angle_rad);
  EXPECT_EQ(response.pose().elbow_angle(), expected.pose.elbow_angle_rad);
  EXPECT_EQ(response.pose().elbow().x(), expected.pose.elbow.x);
  EXPECT_EQ(response.pose().elbow().y(), expected.pose.elbow.y);
  EXPECT_EQ(response.pose().end().x(), expected.pose.end.x);
  EXPECT_EQ(response.pose().end().y(), expected.pose.end.y);
  EXPECT_EQ(response.miss_distance(), expected.miss_distance);
  EXPECT_EQ(response.has_other_pose(), expected.has_other_pose);
  EXPECT_EQ(response.stretch_factor(), expected.stretch_factor);
  EXPECT_EQ(response.soften_distance(), expected.soften_distance);
}

TEST_F(IkServiceLimitsTest, SolveAgreesWithTheSolver) {
  for (const Shaping& shaping : Shapings()) {
    std::set<int> outcomes;
    bool stretched = false, softened = false;
    for (auto [x, y] : Targets()) {
      const v1::SolveRequest request = MakeRequest(x, y, shaping);
      v1::SolveResponse response;
      ASSERT_TRUE(Solve(request, &response).ok()) << shaping.name;
      ExpectSameAnswer(response, Expected(request));
      outcomes.insert(response.outcome());
      stretched |= response.stretch_factor() > 1.0;
      softened |= response.soften_distance() > 0.0;
    }
    if (shaping.limits) {
      EXPECT_TRUE(outcomes.count(v1::LIMITED)) << shaping.name;
    }
    EXPECT_EQ(stretched, shaping.stretch) << shaping.name;
    EXPECT_EQ(softened, shaping.soften > 0) << shaping.name;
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
    EXPECT_EQ(response.stretch_factor_size(), shaping.stretch ? n : 0);
    EXPECT_EQ(response.soften_distance_size(), shaping.soften > 0 ? n : 0);
    for (int i = 0; i < n; ++i) {
      // With any option on, the batch is the scalar solver per target.
      const Solution2 expected =
          Expected(MakeRequest(batch.target_x(i), batch.target_y(i), shaping));
      ASSERT_EQ(response.outcome(i), static_cast<int>(expected.outcome)) << i;
      EXPECT_EQ(response.shoulder_angle(i), expected.pose.shoulder_angle_rad);
      EXPECT_EQ(response.elbow_angle(i), expected.pose.elbow_angle_rad);
      EXPECT_EQ(response.miss_distance(i), expected.miss_distance);
      EXPECT_EQ(response.end_x(i), expected.pose.end.x);
      EXPECT_EQ(response.end_y(i), expected.pose.end.y);
      if (shaping.stretch) {
        EXPECT_EQ(response.stretch_factor(i), expected.stretch_factor);
      }
      if (shaping.soften > 0) {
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
      ExpectSameAnswer(response, Expected(request));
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
  Shaping straight{"straight", [](v1::JointLimits* l) {
                     l->set_shoulder_min(-M_PI);
                     l->set_shoulder_max(M_PI);
                     l->set_elbow_min(-0.1);
                     l->set_elbow_max(0.1);
                   }};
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
