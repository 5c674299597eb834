// The spatial IkService methods (Solve3, Solve3Batch, Solve3Stream) through a
// real gRPC server on an ephemeral loopback port, in process: answers agree
// with the solver bit for bit, bad input gets its code and exact message.
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/two_bone_3d.h"
#include "ik/v1/ik.grpc.pb.h"
#include "server/ikd_server.h"
#include "tests/bad_input_cases.h"
#include "tests/in_process_service.h"
#include "tests/service_requests.h"

namespace ik::server {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class IkService3dTest : public testing::InProcessServiceTest {};

void SetVec3(v1::Vec3* out, Vec3 v) { testing::SetVec3(out, v.x, v.y, v.z); }

// Also the limb of testing::SpreadSolve3Batch.
const Limb3 kLimb{{1.5, -2, 0.5}, 104, 185};

v1::Solve3Request MakeRequest(Vec3 target, Vec3 pole) {
  v1::Solve3Request request;
  SetVec3(request.mutable_limb()->mutable_root(), kLimb.root);
  request.mutable_limb()->set_upper_length(kLimb.upper_length);
  request.mutable_limb()->set_lower_length(kLimb.lower_length);
  SetVec3(request.mutable_target(), target);
  SetVec3(request.mutable_pole(), pole);
  return request;
}

// Targets over every outcome, and poles including degenerate ones.
std::vector<std::pair<Vec3, Vec3>> Cases() {
  std::vector<std::pair<Vec3, Vec3>> cases = {
      {kLimb.root, {0, 0, 50}},            // at the root
      {{290.5, -2, 0.5}, {0, 50, 0}},      // singular stretched
      {{1.5, 79, 0.5}, {50, 0, 0}},        // singular folded
      {{1.5, 10, 0.5}, {0, 0, 9}},         // too close
      {{400, 300, 100}, {0, 0, 100}},      // too far
      {{150, 160, -20}, {150, 160, -20}},  // pole at the target
      {{150, 160, -20}, kLimb.root},       // pole at the root
  };
  for (double x = -300; x <= 300; x += 75) {
    for (double z = -300; z <= 300; z += 100) {
      cases.push_back({{x, 40, z}, {x * 0.3, -100, 7}});
    }
  }
  return cases;
}

Solution3 Expected(const v1::Solve3Request& r) {
  Solve3Options options;
  options.tolerance = r.tolerance();
  if (r.stretch().enabled()) options.stretch = {true, r.stretch().max_ratio()};
  options.soften = r.soften();
  return SolveTwoBone3(kLimb, {r.target().x(), r.target().y(), r.target().z()},
                       {r.pole().x(), r.pole().y(), r.pole().z()}, options);
}

void ExpectSame(const v1::Solve3Response& got, const Solution3& want) {
  EXPECT_EQ(static_cast<int>(got.outcome()), static_cast<int>(want.outcome));
  EXPECT_EQ(got.elbow().x(), want.elbow.x);
  EXPECT_EQ(got.elbow().y(), want.elbow.y);
  EXPECT_EQ(got.elbow().z(), want.elbow.z);
  EXPECT_EQ(got.end().x(), want.end.x);
  EXPECT_EQ(got.end().y(), want.end.y);
  EXPECT_EQ(got.end().z(), want.end.z);
  EXPECT_EQ(got.elbow_angle(), want.elbow_angle_rad);
  EXPECT_EQ(got.bend_normal().x(), want.bend_normal.x);
  EXPECT_EQ(got.bend_normal().y(), want.bend_normal.y);
  EXPECT_EQ(got.bend_normal().z(), want.bend_normal.z);
  EXPECT_EQ(got.miss_distance(), want.miss_distance);
  EXPECT_EQ(got.stretch_factor(), want.stretch_factor);
  EXPECT_EQ(got.soften_distance(), want.soften_distance);
}

TEST_F(IkService3dTest, Solve3AgreesWithSolver) {
  for (auto [target, pole] : Cases()) {
    for (int variant = 0; variant < 3; ++variant) {
      v1::Solve3Request request = MakeRequest(target, pole);
      if (variant == 1) {
        request.mutable_stretch()->set_enabled(true);
        request.mutable_stretch()->set_max_ratio(1.3);
      }
      if (variant == 2) request.set_soften(0.4);
      v1::Solve3Response response;
      ASSERT_TRUE(Solve3(request, &response).ok());
      ExpectSame(response, Expected(request));
    }
  }
}

TEST_F(IkService3dTest, ClassicTriangleOverTheWire) {
  v1::Solve3Request request = MakeRequest({1.5, -2, 225.5}, {1.5, 100, 0.5});
  v1::Solve3Response response;
  ASSERT_TRUE(Solve3(request, &response).ok());
  EXPECT_EQ(response.outcome(), v1::REACHED);
  EXPECT_NEAR(
      response.elbow_angle(),
      std::acos(-1) - std::acos((104.0 * 104 + 185.0 * 185 - 225.0 * 225) /
                                (2.0 * 104 * 185)),
      1e-12);
  EXPECT_GT(response.elbow().y(), -2);            // toward the pole (+y)
  EXPECT_NEAR(response.elbow().x(), 1.5, 1e-12);  // in the plane x = 1.5
  EXPECT_EQ(response.stretch_factor(), 1.0);
}

void ExpectBatchAgrees(const v1::Solve3BatchRequest& batch,
                       const v1::Solve3BatchResponse& response) {
  const int n = batch.target_x_size();
  ASSERT_EQ(response.outcome_size(), n);
  ASSERT_EQ(response.elbow_z_size(), n);
  ASSERT_EQ(response.stretch_factor_size(), batch.stretch().enabled() ? n : 0);
  ASSERT_EQ(response.soften_distance_size(), batch.soften() > 0 ? n : 0);
  Solve3Options options;
  if (batch.stretch().enabled()) {
    options.stretch = {true, batch.stretch().max_ratio()};
  }
  options.soften = batch.soften();
  for (int i = 0; i < n; ++i) {
    const Vec3 pole =
        batch.pole_x_size() > 0
            ? Vec3{batch.pole_x(i), batch.pole_y(i), batch.pole_z(i)}
            : Vec3{batch.pole().x(), batch.pole().y(), batch.pole().z()};
    const Solution3 s = SolveTwoBone3(
        kLimb, {batch.target_x(i), batch.target_y(i), batch.target_z(i)}, pole,
        options);
    ASSERT_EQ(static_cast<int>(response.outcome(i)),
              static_cast<int>(s.outcome))
        << i;
    EXPECT_EQ(response.elbow_x(i), s.elbow.x);
    EXPECT_EQ(response.elbow_y(i), s.elbow.y);
    EXPECT_EQ(response.elbow_z(i), s.elbow.z);
    EXPECT_EQ(response.end_x(i), s.end.x);
    EXPECT_EQ(response.end_y(i), s.end.y);
    EXPECT_EQ(response.end_z(i), s.end.z);
    EXPECT_EQ(response.elbow_angle(i), s.elbow_angle_rad);
    EXPECT_EQ(response.miss_distance(i), s.miss_distance);
    if (response.stretch_factor_size() > 0) {
      EXPECT_EQ(response.stretch_factor(i), s.stretch_factor);
    }
    if (response.soften_distance_size() > 0) {
      EXPECT_EQ(response.soften_distance(i), s.soften_distance);
    }
  }
}

TEST_F(IkService3dTest, Solve3BatchAgreesWithSolver) {
  for (bool per_target : {false, true}) {
    for (int variant = 0; variant < 3; ++variant) {
      v1::Solve3BatchRequest batch =
          testing::SpreadSolve3Batch(500, per_target);
      if (variant == 1) {
        batch.mutable_stretch()->set_enabled(true);
        batch.mutable_stretch()->set_max_ratio(1.2);
      }
      if (variant == 2) batch.set_soften(0.1);
      v1::Solve3BatchResponse response;
      ASSERT_TRUE(stub_->Solve3Batch(Context().get(), batch, &response).ok());
      ExpectBatchAgrees(batch, response);
    }
  }
}

TEST_F(IkService3dTest, LargeSolve3BatchRunsOnWorkersAndAgrees) {
  const v1::Solve3BatchRequest batch = testing::SpreadSolve3Batch(40000, true);
  v1::Solve3BatchResponse response;
  ASSERT_TRUE(stub_->Solve3Batch(Context().get(), batch, &response).ok());
  ExpectBatchAgrees(batch, response);
}

TEST_F(IkService3dTest, EmptyBatchIsAnEmptyAnswer) {
  v1::Solve3BatchResponse response;
  ASSERT_TRUE(stub_
                  ->Solve3Batch(Context().get(),
                                testing::SpreadSolve3Batch(0, false), &response)
                  .ok());
  EXPECT_EQ(response.outcome_size(), 0);
}

// answer_fields: only the asked arrays come back, each equal to the full
// answer's; outcome always does.
TEST_F(IkService3dTest, AnswerFieldsFillOnlyTheAskedArrays) {
  using Fields = std::vector<v1::BatchAnswerField>;
  const struct {
    Fields fields;
    std::set<std::string> arrays;
  } cases[] = {
      {{v1::BATCH_ANSWER_FIELD_ANGLES}, {"elbow_angle"}},
      {{v1::BATCH_ANSWER_FIELD_OUTCOME}, {}},
      {{v1::BATCH_ANSWER_FIELD_ELBOW, v1::BATCH_ANSWER_FIELD_ELBOW},
       {"elbow_x", "elbow_y", "elbow_z"}},
      {{v1::BATCH_ANSWER_FIELD_END, v1::BATCH_ANSWER_FIELD_MISS_DISTANCE},
       {"end_x", "end_y", "end_z", "miss_distance"}},
      {{v1::BATCH_ANSWER_FIELD_STRETCH_FACTOR}, {"stretch_factor"}},
      {{v1::BATCH_ANSWER_FIELD_SOFTEN_DISTANCE}, {"soften_distance"}},
  };
  for (int variant = 0; variant < 3; ++variant) {
    v1::Solve3BatchRequest batch =
        testing::SpreadSolve3Batch(20000, /*per_target_poles=*/true);
    if (variant == 1) {
      batch.mutable_stretch()->set_enabled(true);
      batch.mutable_stretch()->set_max_ratio(1.2);
    }
    if (variant == 2) batch.set_soften(0.1);
    v1::Solve3BatchResponse full;
    ASSERT_TRUE(stub_->Solve3Batch(Context().get(), batch, &full).ok());
    for (const auto& c : cases) {
      SCOPED_TRACE("variant " + std::to_string(variant) + " first " +
                   v1::BatchAnswerField_Name(c.fields[0]));
      v1::Solve3BatchRequest asked = batch;
      for (const v1::BatchAnswerField field : c.fields) {
        asked.add_answer_fields(field);
      }
      v1::Solve3BatchResponse part;
      ASSERT_TRUE(stub_->Solve3Batch(Context().get(), asked, &part).ok());
      std::set<std::string> arrays = c.arrays;
      if (variant != 1) arrays.erase("stretch_factor");
      if (variant != 2) arrays.erase("soften_distance");
      testing::ExpectOnlyAskedArrays(full, part, arrays);
    }
  }
}

TEST_F(IkService3dTest, BadAnswerFieldsAreInvalidArgumentNamingTheIndex) {
  for (const int value : {0, 8, 1000}) {
    v1::Solve3BatchRequest batch = testing::SpreadSolve3Batch(10, false);
    batch.add_answer_fields(v1::BATCH_ANSWER_FIELD_ELBOW);
    batch.mutable_answer_fields()->Add(value);
    v1::Solve3BatchResponse response;
    const grpc::Status status =
        stub_->Solve3Batch(Context().get(), batch, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(
        status.error_message(),
        HasSubstr("answer_fields[1] must be one of "
                  "BATCH_ANSWER_FIELD_OUTCOME, _ANGLES, _END, _ELBOW,"));
    EXPECT_THAT(
        status.error_message(),
        HasSubstr("got " + (value == 0 ? "BATCH_ANSWER_FIELD_UNSPECIFIED (0)"
                                       : std::to_string(value))));
  }
}

TEST_F(IkService3dTest, Solve3StreamAnswersEachRequestInOrder) {
  auto context = Context();
  auto stream = stub_->Solve3Stream(context.get());
  for (auto [target, pole] : Cases()) {
    const v1::Solve3Request request = MakeRequest(target, pole);
    ASSERT_TRUE(stream->Write(request));
    v1::Solve3Response response;
    ASSERT_TRUE(stream->Read(&response));
    ExpectSame(response, Expected(request));
  }
  stream->WritesDone();
  v1::Solve3Response extra;
  EXPECT_FALSE(stream->Read(&extra));
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(IkService3dTest, BadStreamMessageEndsStreamNamingItsIndex) {
  auto context = Context();
  auto stream = stub_->Solve3Stream(context.get());
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(stream->Write(MakeRequest({100, 100, 0}, {0, 0, 1})));
    v1::Solve3Response response;
    ASSERT_TRUE(stream->Read(&response));
  }
  v1::Solve3Request bad = MakeRequest({100, 100, 0}, {0, 0, 1});
  bad.mutable_pole()->set_z(kNaN);
  stream->Write(bad);
  v1::Solve3Response response;
  EXPECT_FALSE(stream->Read(&response));
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "request[3]: pole.z must be finite with magnitude <= 1e+300, got "
            "nan");
  v1::Solve3Response after;
  EXPECT_TRUE(Solve3(MakeRequest({100, 100, 0}, {0, 0, 1}), &after).ok());
}

// The API's bad-input rows (tests/bad_input_cases.h), over gRPC.
TEST_F(IkService3dTest, BadSolve3FieldsAreInvalidArgument) {
  ExpectBadInputRows(testing::BadSolve3Cases(), &v1::IkService::Stub::Solve3);
  // A disabled Stretch is ignored, whatever its max_ratio.
  v1::Solve3Request ignored = MakeRequest({1, 1, 1}, {0, 0, 5});
  ignored.mutable_stretch()->set_max_ratio(0.5);
  v1::Solve3Response response;
  EXPECT_TRUE(Solve3(ignored, &response).ok());
}

TEST_F(IkService3dTest, BadBatchFieldsNameTheIndex) {
  ExpectBadInputRows(testing::BadSolve3BatchCases(),
                     &v1::IkService::Stub::Solve3Batch);
}

TEST_F(IkService3dTest, OverLimitBatchIsResourceExhausted) {
  ServerOptions options;
  options.max_batch = 100;
  StartServer(options);
  v1::Solve3BatchResponse response;
  grpc::Status status = stub_->Solve3Batch(
      Context().get(), testing::SpreadSolve3Batch(101, false), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message(),
            "batch of 101 targets exceeds the server's --max-batch of 100");
  EXPECT_TRUE(stub_
                  ->Solve3Batch(Context().get(),
                                testing::SpreadSolve3Batch(100, false),
                                &response)
                  .ok());
}

TEST_F(IkService3dTest, ExpiredDeadlineIsNotComputed) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() -
                       std::chrono::seconds(1));
  v1::Solve3Response response;
  const grpc::Status status =
      stub_->Solve3(&context, MakeRequest({1, 1, 1}, {0, 0, 1}), &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

}  // namespace
}  // namespace ik::server
