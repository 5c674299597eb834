// The joint-frame IkService methods (SolveJoints, SolveJointsBatch,
// SolveJointsStream) and the spatial elbow limits, through a real gRPC server
// on an ephemeral loopback port, in process. Expected answers owe nothing to
// the converters under test: worked by hand (the 104/185/225 triangle), or
// the solver's answer to a domain request built here field by field.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/two_bone_3d.h"
#include "ik/two_bone_joints.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/ikd_server.h"
#include "server/service/ik_service.h"
#include "server/service/solve_joints_handlers.h"
#include "tests/bad_input_cases.h"
#include "tests/in_process_service.h"
#include "tests/process_util.h"
#include "tests/service_requests.h"

namespace ik::server {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = std::numbers::pi;
// Hand-worked values are compared to this, in radians or limb units (the
// chain is ~300 units long; the solver is exact to ~1e-13 there).
constexpr double kTolerance = 1e-9;

// The 104/185/225 triangle by the law of cosines, in radians: the angle at
// the root between the upper bone and root -> target (54.4412 degrees) and
// the interior angle at the elbow (98.3439 degrees).
const double kRootAngle =
    std::acos((104.0 * 104 + 225.0 * 225 - 185.0 * 185) / (2.0 * 104 * 225));
const double kInteriorAngle =
    std::acos((104.0 * 104 + 185.0 * 185 - 225.0 * 225) / (2.0 * 104 * 185));
// The limits of the limited cases: a bend of at most 1 rad, below the
// triangle's (1.4252 rad), so the end stops short of the target, at the
// root -> end distance of that bend (the law of cosines, 256.58).
constexpr double kMaxBend = 1.0;
const double kReachAtMaxBend =
    std::sqrt(104.0 * 104 + 185.0 * 185 + 2.0 * 104 * 185 * std::cos(kMaxBend));

class IkServiceJointsTest : public testing::InProcessServiceTest {};

void ExpectVec(const v1::Vec3& got, Vec3 want, double tolerance) {
  EXPECT_NEAR(got.x(), want.x, tolerance);
  EXPECT_NEAR(got.y(), want.y, tolerance);
  EXPECT_NEAR(got.z(), want.z, tolerance);
}

void ExpectQuat(const v1::Quat& got, Quat want, double tolerance) {
  EXPECT_NEAR(got.x(), want.x, tolerance);
  EXPECT_NEAR(got.y(), want.y, tolerance);
  EXPECT_NEAR(got.z(), want.z, tolerance);
  EXPECT_NEAR(got.w(), want.w, tolerance);
}

// A turn of `angle` radians about +z, as a quaternion with w >= 0.
Quat TurnAboutZ(double angle) {
  const Quat q{0, 0, std::sin(angle / 2), std::cos(angle / 2)};
  return q.w >= 0 ? q : Quat{0, 0, -q.z, -q.w};
}

// The straight arm along +x (tests/service_requests.h): the root turns up by
// the root angle about +z, toward the pole at +y; the elbow closes by the
// bend (pi - interior), a negative turn about +z (a positive one opens it).
TEST_F(IkServiceJointsTest, StraightArmAnswersTheGoldenTriangle) {
  v1::SolveJointsResponse response;
  ASSERT_TRUE(SolveJoints(testing::StraightArmJointsRequest(), &response).ok());
  EXPECT_EQ(response.outcome(), v1::REACHED);
  const double bend = kPi - kInteriorAngle;
  EXPECT_NEAR(kRootAngle * 180 / kPi, 54.4412, 1e-4);
  EXPECT_NEAR(kInteriorAngle * 180 / kPi, 98.3439, 1e-4);
  ExpectQuat(response.root_correction(), TurnAboutZ(kRootAngle), kTolerance);
  ExpectQuat(response.elbow_correction(), TurnAboutZ(-bend), kTolerance);
  ExpectQuat(response.end_correction(), Quat{}, 0);
  const Vec3 elbow{104 * std::cos(kRootAngle), 104 * std::sin(kRootAngle), 0};
  ExpectVec(response.elbow(), elbow, kTolerance);
  ExpectVec(response.end(), {225, 0, 0}, kTolerance);
  EXPECT_NEAR(response.elbow_angle(), bend, kTolerance);
  EXPECT_LT(response.miss_distance(), kTolerance);
  EXPECT_EQ(response.soften_distance(), 0);
  // The frames after the corrections: the root turned by the root angle, the
  // elbow and end by the root angle less the bend; origins at the joints.
  const double end_turn = kRootAngle - bend;
  ExpectVec(response.root_joint().x_axis(),
            {std::cos(kRootAngle), std::sin(kRootAngle), 0}, kTolerance);
  ExpectVec(response.root_joint().origin(), {0, 0, 0}, 0);
  ExpectVec(response.elbow_joint().x_axis(),
            {std::cos(end_turn), std::sin(end_turn), 0}, kTolerance);
  ExpectVec(response.elbow_joint().y_axis(),
            {-std::sin(end_turn), std::cos(end_turn), 0}, kTolerance);
  ExpectVec(response.elbow_joint().origin(), elbow, kTolerance);
  ExpectVec(response.end_joint().x_axis(),
            {std::cos(end_turn), std::sin(end_turn), 0}, kTolerance);
  ExpectVec(response.end_joint().z_axis(), {0, 0, 1}, kTolerance);
  ExpectVec(response.end_joint().origin(), {225, 0, 0}, kTolerance);
}

// The same arm moved as a whole (turned a quarter about +x, translated,
// scaled by 2: the root's matrix carries all of it): the corrections are
// local, so they are the same; the positions move with the arm.
TEST_F(IkServiceJointsTest, AMovedAndScaledArmGetsTheSameLocalCorrections) {
  // p -> 2 * Rx(90) * p + (10, -20, 30): x stays, y -> z, z -> -y.
  const auto place = [](double x, double y, double z) {
    return Vec3{2 * x + 10, -2 * z - 20, 2 * y + 30};
  };
  v1::SolveJointsRequest request = testing::StraightArmJointsRequest();
  for (v1::Frame3* frame :
       {request.mutable_root_joint(), request.mutable_elbow_joint(),
        request.mutable_end_joint()}) {
    const double x = frame->origin().x();
    testing::SetVec3(frame->mutable_x_axis(), 2, 0, 0);
    testing::SetVec3(frame->mutable_y_axis(), 0, 0, 2);
    testing::SetVec3(frame->mutable_z_axis(), 0, -2, 0);
    const Vec3 origin = place(x, 0, 0);
    testing::SetVec3(frame->mutable_origin(), origin.x, origin.y, origin.z);
  }
  const Vec3 target = place(225, 0, 0), pole = place(0, 100, 0);
  testing::SetVec3(request.mutable_target(), target.x, target.y, target.z);
  testing::SetVec3(request.mutable_pole(), pole.x, pole.y, pole.z);
  v1::SolveJointsResponse response;
  ASSERT_TRUE(SolveJoints(request, &response).ok());
  EXPECT_EQ(response.outcome(), v1::REACHED);
  const double bend = kPi - kInteriorAngle;
  ExpectQuat(response.root_correction(), TurnAboutZ(kRootAngle), kTolerance);
  ExpectQuat(response.elbow_correction(), TurnAboutZ(-bend), kTolerance);
  ExpectVec(response.elbow(),
            place(104 * std::cos(kRootAngle), 104 * std::sin(kRootAngle), 0),
            2 * kTolerance);
  ExpectVec(response.end(), target, 2 * kTolerance);
  // Angles are in root coordinates; the miss in model units.
  EXPECT_NEAR(response.elbow_angle(), bend, kTolerance);
  EXPECT_LT(response.miss_distance(), 2 * kTolerance);
}

// A domain request built field by field, and the same request as a message
// built from its numbers here (not by the converters under test).
struct Chain {
  JointsRequest domain;
  v1::SolveJointsRequest message;
};

void Set(v1::Vec3* out, Vec3 v) { testing::SetVec3(out, v.x, v.y, v.z); }

void Set(v1::Frame3* out, const Frame3& f) {
  Set(out->mutable_x_axis(), f.x_axis);
  Set(out->mutable_y_axis(), f.y_axis);
  Set(out->mutable_z_axis(), f.z_axis);
  Set(out->mutable_origin(), f.origin);
}

v1::SolveJointsRequest MessageOf(const JointsRequest& r) {
  v1::SolveJointsRequest m;
  Set(m.mutable_root_joint(), r.root_joint);
  Set(m.mutable_elbow_joint(), r.elbow_joint);
  Set(m.mutable_end_joint(), r.end_joint);
  Set(m.mutable_target(), r.target);
  Set(m.mutable_pole(), r.pole);
  Set(m.mutable_elbow_axis(), r.elbow_axis);
  m.set_twist_angle(r.twist_angle_rad);
  m.set_weight(r.weight);
  m.set_soften(r.soften);
  m.set_tolerance(r.tolerance);
  if (r.elbow_limits) {
    m.mutable_elbow_limits()->set_min_angle(r.elbow_limits->min_angle_rad);
    m.mutable_elbow_limits()->set_max_angle(r.elbow_limits->max_angle_rad);
  }
  if (r.end_rotation) {
    m.mutable_end_rotation()->set_x(r.end_rotation->x);
    m.mutable_end_rotation()->set_y(r.end_rotation->y);
    m.mutable_end_rotation()->set_z(r.end_rotation->z);
    m.mutable_end_rotation()->set_w(r.end_rotation->w);
  }
  m.set_end_rotation_weight(r.end_rotation_weight);
  return m;
}

// Chains over the outcomes and every option: targets near and far, skewed
// hinges, twist, weight, soften, limits, end rotations, a root frame that
// is mirrored and unevenly scaled.
std::vector<Chain> Chains() {
  std::vector<Chain> chains;
  const Frame3 root{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1.5, -2, 0.5}};
  const Frame3 elbow{{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}, {105.5, -2, 0.5}};
  const Frame3 end{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {105.5, 183, 0.5}};
  int i = 0;
  for (const Vec3 target :
       {Vec3{150, 160, -20}, Vec3{400, 300, 100}, Vec3{1.5, 10, 0.5},
        Vec3{1.5, -2, 0.5}, Vec3{-120, 40, 90}, Vec3{60, -150, -60}}) {
    for (int variant = 0; variant < 7; ++variant, ++i) {
      JointsRequest r;
      r.root_joint = root;
      r.elbow_joint = elbow;
      r.end_joint = end;
      r.target = target;
      r.pole = {0, 50, 80 - 10.0 * i};
      switch (variant) {
        case 1:
          r.elbow_axis = {0.3, -0.2, 1};
          r.twist_angle_rad = 0.4;
          break;
        case 2:
          r.weight = 0.6;
          r.soften = 0.3;
          break;
        case 3:
          r.elbow_limits = HingeLimits{0.5, 1.2};
          r.tolerance = 1e-6;
          break;
        case 4:
          r.end_rotation = Quat{0.2, -0.1, 0.4, 0.8};
          r.end_rotation_weight = 0.7;
          break;
        case 5:  // a mirrored, unevenly scaled parent's root frame
          r.root_joint.x_axis = {-2, 0, 0};
          r.root_joint.y_axis = {0, 3, 0};
          r.root_joint.z_axis = {0, 0.5, 1.5};
          r.elbow_joint.x_axis = {0, 3, 0};
          r.elbow_joint.y_axis = {2, 0, 0};
          r.elbow_joint.z_axis = {0, 0.5, 1.5};
          break;
        case 6:
          r.pole = r.target;  // a degenerate pole: on the root -> target line
          break;
        default:
          break;
      }
      chains.push_back({r, MessageOf(r)});
    }
  }
  return chains;
}

void ExpectVecEq(const v1::Vec3& got, Vec3 want) {
  EXPECT_EQ(got.x(), want.x);
  EXPECT_EQ(got.y(), want.y);
  EXPECT_EQ(got.z(), want.z);
}

void ExpectFrameEq(const v1::Frame3& got, const Frame3& want) {
  ExpectVecEq(got.x_axis(), want.x_axis);
  ExpectVecEq(got.y_axis(), want.y_axis);
  ExpectVecEq(got.z_axis(), want.z_axis);
  ExpectVecEq(got.origin(), want.origin);
}

void ExpectQuatEq(const v1::Quat& got, Quat want) {
  EXPECT_EQ(got.x(), want.x);
  EXPECT_EQ(got.y(), want.y);
  EXPECT_EQ(got.z(), want.z);
  EXPECT_EQ(got.w(), want.w);
}

// Bit for bit the solver's answer.
void ExpectSame(const v1::SolveJointsResponse& got,
                const JointsSolution& want) {
  EXPECT_EQ(static_cast<int>(got.outcome()), static_cast<int>(want.outcome));
  ExpectQuatEq(got.root_correction(), want.root_correction);
  ExpectQuatEq(got.elbow_correction(), want.elbow_correction);
  ExpectQuatEq(got.end_correction(), want.end_correction);
  ExpectVecEq(got.elbow(), want.elbow);
  ExpectVecEq(got.end(), want.end);
  EXPECT_EQ(got.elbow_angle(), want.elbow_angle_rad);
  EXPECT_EQ(got.miss_distance(), want.miss_distance);
  EXPECT_EQ(got.soften_distance(), want.soften_distance);
  ExpectFrameEq(got.root_joint(), want.root_joint);
  ExpectFrameEq(got.elbow_joint(), want.elbow_joint);
  ExpectFrameEq(got.end_joint(), want.end_joint);
}

TEST_F(IkServiceJointsTest, SolveJointsAgreesWithTheSolver) {
  std::set<int> outcomes;
  for (const Chain& chain : Chains()) {
    ASSERT_FALSE(ValidateJointsRequest(chain.domain).has_value());
    v1::SolveJointsResponse response;
    ASSERT_TRUE(SolveJoints(chain.message, &response).ok());
    ExpectSame(response, SolveTwoBoneJoints(chain.domain));
    outcomes.insert(response.outcome());
  }
  // Every outcome of the table is among them, LIMITED included.
  EXPECT_EQ(outcomes, (std::set<int>{v1::REACHED, v1::TOO_FAR, v1::TOO_CLOSE,
                                     v1::TARGET_AT_ROOT, v1::LIMITED}));
}

TEST_F(IkServiceJointsTest, LimitsBindAtTheNearestAllowedBend) {
  v1::SolveJointsRequest request = testing::StraightArmJointsRequest();
  request.mutable_elbow_limits()->set_max_angle(kMaxBend);
  v1::SolveJointsResponse response;
  ASSERT_TRUE(SolveJoints(request, &response).ok());
  EXPECT_EQ(response.outcome(), v1::LIMITED);
  EXPECT_NEAR(response.elbow_angle(), kMaxBend, kTolerance);
  // The end on the root -> target ray at the bend's distance.
  ExpectVec(response.end(), {kReachAtMaxBend, 0, 0}, kTolerance);
  EXPECT_NEAR(response.miss_distance(), kReachAtMaxBend - 225, kTolerance);
  // Limits that hold change nothing.
  request.mutable_elbow_limits()->set_max_angle(2.0);
  ASSERT_TRUE(SolveJoints(request, &response).ok());
  EXPECT_EQ(response.outcome(), v1::REACHED);
}

// Unset weight and end_rotation_weight are 1, unset elbow_axis +z: the same
// answer as with them set so.
TEST_F(IkServiceJointsTest, UnsetOptionalFieldsMeanTheirDefaults) {
  const v1::SolveJointsRequest unset = testing::StraightArmJointsRequest();
  v1::SolveJointsRequest set = unset;
  set.set_weight(1);
  set.set_end_rotation_weight(1);
  testing::SetVec3(set.mutable_elbow_axis(), 0, 0, 1);
  v1::SolveJointsResponse a, b;
  ASSERT_TRUE(SolveJoints(unset, &a).ok());
  ASSERT_TRUE(SolveJoints(set, &b).ok());
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  // weight 0: no correction at all.
  set.set_weight(0);
  ASSERT_TRUE(SolveJoints(set, &b).ok());
  ExpectQuat(b.root_correction(), Quat{}, 0);
  ExpectQuat(b.elbow_correction(), Quat{}, 0);
  EXPECT_EQ(b.outcome(), v1::REACHED);  // the full-weight solve's
  ExpectVec(b.end(), {289, 0, 0}, kTolerance);
}

void ExpectBatchAgrees(const std::vector<Chain>& chains,
                       const v1::SolveJointsBatchResponse& response) {
  ASSERT_EQ(response.chains_size(), static_cast<int>(chains.size()));
  for (std::size_t i = 0; i < chains.size(); ++i) {
    SCOPED_TRACE(i);
    ExpectSame(response.chains(static_cast<int>(i)),
               SolveTwoBoneJoints(chains[i].domain));
  }
}

TEST_F(IkServiceJointsTest, BatchAnswersEveryChainInRequestOrder) {
  std::vector<Chain> chains = Chains();
  // Reversed, so that request order is not the order Chains() builds them.
  std::reverse(chains.begin(), chains.end());
  v1::SolveJointsBatchRequest batch;
  for (const Chain& chain : chains) *batch.add_chains() = chain.message;
  v1::SolveJointsBatchResponse response;
  ASSERT_TRUE(SolveJointsBatch(batch, &response).ok());
  ExpectBatchAgrees(chains, response);
}

// Over kInlineBatchLimit chains: the batch runs on the worker pool, in
// several chunks.
TEST_F(IkServiceJointsTest, LargeBatchRunsOnWorkersAndAgrees) {
  const std::vector<Chain> kinds = Chains();
  std::vector<Chain> chains;
  v1::SolveJointsBatchRequest batch;
  for (std::size_t i = 0; i < kInlineBatchLimit + kJointsBatchChunk; ++i) {
    chains.push_back(kinds[i % kinds.size()]);
    *batch.add_chains() = chains.back().message;
  }
  v1::SolveJointsBatchResponse response;
  ASSERT_TRUE(SolveJointsBatch(batch, &response).ok());
  ExpectBatchAgrees(chains, response);
}

TEST_F(IkServiceJointsTest, EmptyBatchIsAnEmptyAnswer) {
  v1::SolveJointsBatchResponse response;
  ASSERT_TRUE(SolveJointsBatch(v1::SolveJointsBatchRequest(), &response).ok());
  EXPECT_EQ(response.chains_size(), 0);
}

TEST_F(IkServiceJointsTest, StreamAnswersEachRequestInOrder) {
  auto context = Context();
  auto stream = stub_->SolveJointsStream(context.get());
  for (const Chain& chain : Chains()) {
    ASSERT_TRUE(stream->Write(chain.message));
    v1::SolveJointsResponse response;
    ASSERT_TRUE(stream->Read(&response));
    ExpectSame(response, SolveTwoBoneJoints(chain.domain));
  }
  stream->WritesDone();
  v1::SolveJointsResponse extra;
  EXPECT_FALSE(stream->Read(&extra));
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(IkServiceJointsTest, BadStreamMessageEndsTheStreamNamingItsIndex) {
  auto context = Context();
  auto stream = stub_->SolveJointsStream(context.get());
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(stream->Write(testing::StraightArmJointsRequest()));
    v1::SolveJointsResponse response;
    ASSERT_TRUE(stream->Read(&response));
  }
  v1::SolveJointsRequest bad = testing::StraightArmJointsRequest();
  bad.set_weight(kNaN);
  stream->Write(bad);
  v1::SolveJointsResponse response;
  EXPECT_FALSE(stream->Read(&response));
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "request[3]: weight must be in [0, 1], got nan");
  v1::SolveJointsResponse after;
  EXPECT_TRUE(SolveJoints(testing::StraightArmJointsRequest(), &after).ok());
}

// The API's bad-input rows (tests/bad_input_cases.h), over gRPC: every
// field named, with its value.
TEST_F(IkServiceJointsTest, BadFieldsAreInvalidArgumentNamingTheField) {
  ExpectBadInputRows(testing::BadSolveJointsCases(),
                     &v1::IkService::Stub::SolveJoints);
}

TEST_F(IkServiceJointsTest, BadBatchChainsNameTheirIndex) {
  ExpectBadInputRows(testing::BadSolveJointsBatchCases(),
                     &v1::IkService::Stub::SolveJointsBatch);
}

// A server whose flag GetParam() ("--max-batch" or "--max-chains") is 100,
// the other at its default, refuses 101 chains RESOURCE_EXHAUSTED naming
// that flag, and answers 100.
class IkServiceJointsCapTest
    : public IkServiceJointsTest,
      public ::testing::WithParamInterface<std::string> {};

TEST_P(IkServiceJointsCapTest, OverLimitBatchIsResourceExhaustedNamingTheFlag) {
  const std::string& flag = GetParam();
  ServerOptions options;
  (flag == "--max-batch" ? options.max_batch : options.max_chains) = 100;
  StartServer(options);
  v1::SolveJointsBatchResponse response;
  grpc::Status status =
      SolveJointsBatch(testing::SpreadSolveJointsBatch(101, true), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message(),
            "batch of 101 chains exceeds the server's " + flag + " of 100");
  EXPECT_TRUE(
      SolveJointsBatch(testing::SpreadSolveJointsBatch(100, true), &response)
          .ok());
  EXPECT_EQ(response.chains_size(), 100);
}

INSTANTIATE_TEST_SUITE_P(BindingFlags, IkServiceJointsCapTest,
                         ::testing::Values("--max-batch", "--max-chains"),
                         [](const auto& param_info) {
                           return std::string(param_info.param == "--max-batch"
                                                  ? "MaxBatch"
                                                  : "MaxChains");
                         });

TEST_F(IkServiceJointsTest, ExpiredDeadlineIsNotComputed) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() -
                       std::chrono::seconds(1));
  v1::SolveJointsResponse response;
  const grpc::Status status = stub_->SolveJoints(
      &context, testing::StraightArmJointsRequest(), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

// Calls, codes and outcomes under the method labels of docs/architecture.md.
TEST_F(IkServiceJointsTest, MetricsCountTheMethodsAndOutcomes) {
  StartServer({}, /*metrics=*/true);
  ASSERT_FALSE(server_->metrics_address().empty());
  const auto sample = [this](const std::string& key) {
    return testing::SampleValue(
        testing::ScrapeMetrics(server_->metrics_address()), key);
  };
  const std::string reached = R"(ik_solves_total{outcome="reached"})";
  const double reached_before = sample(reached);
  v1::SolveJointsResponse response;
  ASSERT_TRUE(SolveJoints(testing::StraightArmJointsRequest(), &response).ok());
  v1::SolveJointsRequest bad = testing::StraightArmJointsRequest();
  bad.set_weight(2);
  EXPECT_FALSE(SolveJoints(bad, &response).ok());
  v1::SolveJointsBatchRequest batch;
  for (int i = 0; i < 3; ++i) {
    *batch.add_chains() = testing::StraightArmJointsRequest();
  }
  v1::SolveJointsBatchResponse batch_response;
  ASSERT_TRUE(SolveJointsBatch(batch, &batch_response).ok());
  {
    auto context = Context();
    auto stream = stub_->SolveJointsStream(context.get());
    ASSERT_TRUE(stream->Write(testing::StraightArmJointsRequest()));
    ASSERT_TRUE(stream->Read(&response));
    stream->WritesDone();
    EXPECT_TRUE(stream->Finish().ok());
  }
  // The stream's call is recorded once gRPC is done with it.
  const std::string stream_ok =
      R"(ik_rpc_requests_total{code="ok",method="solve_joints_stream"})";
  for (int i = 0; i < 100 && sample(stream_ok) < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(sample(R"(ik_rpc_requests_total{code="ok",method="solve_joints"})"),
            1);
  EXPECT_EQ(
      sample(
          R"(ik_rpc_requests_total{code="invalid_argument",method="solve_joints"})"),
      1);
  EXPECT_EQ(
      sample(R"(ik_rpc_requests_total{code="ok",method="solve_joints_batch"})"),
      1);
  EXPECT_EQ(sample(stream_ok), 1);
  EXPECT_EQ(sample(R"(ik_rpc_in_flight{method="solve_joints_batch"})"), 0);
  // One chain, three in the batch and one in the stream reached the target.
  EXPECT_EQ(sample(reached) - reached_before, 5);
}

// --- the spatial limb's elbow limits ---------------------------------------

v1::Solve3Request GoldenSolve3() {
  v1::Solve3Request request;
  testing::SetVec3(request.mutable_limb()->mutable_root(), 1.5, -2, 0.5);
  request.mutable_limb()->set_upper_length(104);
  request.mutable_limb()->set_lower_length(185);
  testing::SetVec3(request.mutable_target(), 226.5, -2, 0.5);
  testing::SetVec3(request.mutable_pole(), 1.5, 100, 0.5);
  return request;
}

TEST_F(IkServiceJointsTest, Solve3WithElbowLimitsAnswersLimited) {
  v1::Solve3Request request = GoldenSolve3();
  request.mutable_elbow_limits()->set_max_angle(kMaxBend);
  v1::Solve3Response response;
  ASSERT_TRUE(Solve3(request, &response).ok());
  EXPECT_EQ(response.outcome(), v1::LIMITED);
  EXPECT_NEAR(response.elbow_angle(), kMaxBend, kTolerance);
  ExpectVec(response.end(), {1.5 + kReachAtMaxBend, -2, 0.5}, kTolerance);
  // As the solver answers with the same limits.
  Solve3Options options;
  options.elbow_limits = HingeLimits{0.0, kMaxBend};
  const Solution3 want = SolveTwoBone3(
      {{1.5, -2, 0.5}, 104, 185}, {226.5, -2, 0.5}, {1.5, 100, 0.5}, options);
  EXPECT_EQ(response.end().x(), want.end.x);
  EXPECT_EQ(response.elbow().y(), want.elbow.y);
  EXPECT_EQ(response.miss_distance(), want.miss_distance);
  // Limits that hold change nothing, bit for bit.
  v1::Solve3Response free, held;
  ASSERT_TRUE(Solve3(GoldenSolve3(), &free).ok());
  request.mutable_elbow_limits()->set_max_angle(2.0);
  ASSERT_TRUE(Solve3(request, &held).ok());
  EXPECT_EQ(held.SerializeAsString(), free.SerializeAsString());
}

TEST_F(IkServiceJointsTest, Solve3BatchWithElbowLimitsAnswersLimited) {
  v1::Solve3BatchRequest batch = testing::SpreadSolve3Batch(200, false);
  batch.mutable_elbow_limits()->set_min_angle(0.5);
  batch.mutable_elbow_limits()->set_max_angle(1.5);
  v1::Solve3BatchResponse response;
  ASSERT_TRUE(stub_->Solve3Batch(Context().get(), batch, &response).ok());
  ASSERT_EQ(response.outcome_size(), 200);
  Solve3Options options;
  options.elbow_limits = HingeLimits{0.5, 1.5};
  int limited = 0;
  for (int i = 0; i < 200; ++i) {
    const Solution3 want =
        SolveTwoBone3({{1.5, -2, 0.5}, 104, 185},
                      {batch.target_x(i), batch.target_y(i), batch.target_z(i)},
                      {0, 0, 80}, options);
    ASSERT_EQ(static_cast<int>(response.outcome(i)),
              static_cast<int>(want.outcome))
        << i;
    EXPECT_EQ(response.elbow_angle(i), want.elbow_angle_rad) << i;
    EXPECT_GE(response.elbow_angle(i), 0.5 - kTolerance) << i;
    EXPECT_LE(response.elbow_angle(i), 1.5 + kTolerance) << i;
    limited += response.outcome(i) == v1::LIMITED;
  }
  EXPECT_GT(limited, 0);
}

}  // namespace
}  // namespace ik::server
