#include "server/service/request_validation.h"

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ik::server {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

v1::SolveRequest ValidRequest() {
  v1::SolveRequest request;
  request.mutable_limb()->set_upper_length(104);
  request.mutable_limb()->set_lower_length(185);
  request.mutable_target()->set_x(150);
  request.mutable_target()->set_y(160);
  return request;
}

TEST(FormatValueTest, ShortestRoundTrip) {
  EXPECT_EQ(FormatValue(-1), "-1");
  EXPECT_EQ(FormatValue(0.1), "0.1");
  EXPECT_EQ(FormatValue(1e301), "1e+301");
  EXPECT_EQ(FormatValue(kNaN), "nan");
  EXPECT_EQ(FormatValue(-kInf), "-inf");
  EXPECT_EQ(FormatValue(-0.0), "-0");
}

// A bad field and the exact message it must produce.
struct BadInput {
  std::string name;
  std::function<void(v1::SolveRequest*)> mutate;
  std::string message;
};

class SolveRequestValidationTest : public testing::TestWithParam<BadInput> {};

TEST_P(SolveRequestValidationTest, NamesFieldAndValue) {
  v1::SolveRequest request = ValidRequest();
  GetParam().mutate(&request);
  const grpc::Status status = ValidateSolveRequest(request);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    BadFields, SolveRequestValidationTest,
    testing::Values(
        BadInput{"NegativeUpper",
                 [](auto* r) { r->mutable_limb()->set_upper_length(-1); },
                 "limb.upper_length must be finite and > 0 (at most 1e+300), "
                 "got -1"},
        BadInput{"ZeroLower",
                 [](auto* r) { r->mutable_limb()->set_lower_length(0); },
                 "limb.lower_length must be finite and > 0 (at most 1e+300), "
                 "got 0"},
        BadInput{"NaNUpper",
                 [](auto* r) { r->mutable_limb()->set_upper_length(kNaN); },
                 "limb.upper_length must be finite and > 0 (at most 1e+300), "
                 "got nan"},
        BadInput{"InfLower",
                 [](auto* r) { r->mutable_limb()->set_lower_length(kInf); },
                 "limb.lower_length must be finite and > 0 (at most 1e+300), "
                 "got inf"},
        BadInput{"HugeLower",
                 [](auto* r) { r->mutable_limb()->set_lower_length(1e301); },
                 "limb.lower_length must be finite and > 0 (at most 1e+300), "
                 "got 1e+301"},
        BadInput{
            "NaNRootX",
            [](auto* r) { r->mutable_limb()->mutable_root()->set_x(kNaN); },
            "limb.root.x must be finite with magnitude <= 1e+300, got nan"},
        BadInput{
            "InfRootY",
            [](auto* r) { r->mutable_limb()->mutable_root()->set_y(-kInf); },
            "limb.root.y must be finite with magnitude <= 1e+300, got "
            "-inf"},
        BadInput{"NaNTargetX",
                 [](auto* r) { r->mutable_target()->set_x(kNaN); },
                 "target.x must be finite with magnitude <= 1e+300, got nan"},
        BadInput{"HugeTargetY",
                 [](auto* r) { r->mutable_target()->set_y(-1e308); },
                 "target.y must be finite with magnitude <= 1e+300, got "
                 "-1e+308"},
        BadInput{"NegativeTolerance", [](auto* r) { r->set_tolerance(-0.5); },
                 "tolerance must be finite and >= 0 (0 = default, at most "
                 "1e+300), got -0.5"},
        BadInput{"NaNTolerance", [](auto* r) { r->set_tolerance(kNaN); },
                 "tolerance must be finite and >= 0 (0 = default, at most "
                 "1e+300), got nan"},
        BadInput{"InfReferenceDirection",
                 [](auto* r) { r->mutable_reference_direction()->set_y(kInf); },
                 "reference_direction.y must be finite with magnitude <= "
                 "1e+300, got inf"},
        BadInput{"UnknownBend",
                 [](auto* r) { r->set_bend(static_cast<v1::Bend>(7)); },
                 "bend must be BEND_UNSPECIFIED, BEND_POSITIVE or "
                 "BEND_NEGATIVE, got 7"},
        BadInput{"MissingLimb", [](auto* r) { r->clear_limb(); },
                 "limb.upper_length must be finite and > 0 (at most 1e+300), "
                 "got 0"}),
    [](const testing::TestParamInfo<BadInput>& param_info) {
      return param_info.param.name;
    });

TEST(SolveRequestValidationTest, AcceptsValidEdgeValues) {
  for (double value : {-0.0, 5e-324, 1e300, -1e300}) {
    v1::SolveRequest request = ValidRequest();
    request.mutable_target()->set_x(value);
    request.mutable_limb()->mutable_root()->set_y(value);
    EXPECT_TRUE(ValidateSolveRequest(request).ok()) << value;
  }
  v1::SolveRequest request = ValidRequest();
  request.mutable_limb()->set_upper_length(5e-324);
  request.set_tolerance(1e300);
  request.set_bend(v1::BEND_NEGATIVE);
  EXPECT_TRUE(ValidateSolveRequest(request).ok());
}

v1::SolveBatchRequest ValidBatch(int n) {
  v1::SolveBatchRequest request;
  request.mutable_limb()->set_upper_length(1);
  request.mutable_limb()->set_lower_length(1);
  for (int i = 0; i < n; ++i) {
    request.add_target_x(i * 0.1);
    request.add_target_y(0.5);
  }
  return request;
}

TEST(SolveBatchRequestValidationTest, AcceptsEmptyAndFullBatches) {
  EXPECT_TRUE(ValidateSolveBatchRequest(ValidBatch(0), {.max_batch = 10}).ok());
  EXPECT_TRUE(
      ValidateSolveBatchRequest(ValidBatch(10), {.max_batch = 10}).ok());
}

TEST(SolveBatchRequestValidationTest, OverLimitIsResourceExhausted) {
  const grpc::Status status =
      ValidateSolveBatchRequest(ValidBatch(11), {.max_batch = 10});
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message(),
            "batch of 11 targets exceeds the server's --max-batch of 10");
}

TEST(SolveBatchRequestValidationTest, MismatchedArrays) {
  v1::SolveBatchRequest request = ValidBatch(3);
  request.add_target_x(1);
  const grpc::Status status =
      ValidateSolveBatchRequest(request, {.max_batch = 10});
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "target_x and target_y must have equal lengths, got 4 and 3");
}

TEST(SolveBatchRequestValidationTest, NamesTheBadIndex) {
  v1::SolveBatchRequest request = ValidBatch(5);
  request.set_target_y(3, kNaN);
  grpc::Status status = ValidateSolveBatchRequest(request, {.max_batch = 10});
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "target_y[3] must be finite with magnitude <= 1e+300, got nan");
  request = ValidBatch(5);
  request.set_target_x(4, -kInf);
  status = ValidateSolveBatchRequest(request, {.max_batch = 10});
  EXPECT_THAT(status.error_message(), HasSubstr("target_x[4]"));
  EXPECT_THAT(status.error_message(), HasSubstr("got -inf"));
}

TEST(SolveBatchRequestValidationTest, ChecksLimbAndTolerance) {
  v1::SolveBatchRequest request = ValidBatch(2);
  request.mutable_limb()->set_lower_length(-3);
  EXPECT_THAT(
      ValidateSolveBatchRequest(request, {.max_batch = 10}).error_message(),
      HasSubstr("limb.lower_length must be finite and > 0"));
  request = ValidBatch(2);
  request.set_tolerance(-1);
  EXPECT_THAT(
      ValidateSolveBatchRequest(request, {.max_batch = 10}).error_message(),
      HasSubstr("tolerance must be finite and >= 0"));
}

// Limits, stretch and soften (the full table of messages is in
// tests/ik_service_limits_test.cc): the order of the checks.
TEST(ReachOptionsValidationTest, FieldRulesComeBeforeCombinations) {
  v1::SolveRequest request = ValidRequest();
  request.mutable_limits()->set_elbow_max(1);
  request.set_soften(7);  // Bad on its own and combined with limits.
  EXPECT_EQ(ValidateSolveRequest(request).error_message(),
            "soften must be in [0, 1], got 7");
  request.set_soften(0.5);
  EXPECT_EQ(ValidateSolveRequest(request).error_message(),
            "limits cannot be combined with soften, got soften 0.5");
  // A bad limb comes first of all.
  request.mutable_limb()->set_upper_length(0);
  EXPECT_THAT(ValidateSolveRequest(request).error_message(),
              HasSubstr("limb.upper_length"));
}

TEST(ReachOptionsValidationTest, AcceptsEdgeValues) {
  v1::SolveRequest request = ValidRequest();
  request.mutable_limits()->set_shoulder_min(-M_PI);
  request.mutable_limits()->set_shoulder_max(M_PI);
  request.mutable_limits()->set_elbow_min(-M_PI);
  request.mutable_limits()->set_elbow_max(-M_PI);
  EXPECT_TRUE(ValidateSolveRequest(request).ok());
  request.mutable_limits()->set_elbow_max(std::nextafter(M_PI, 4.0));
  EXPECT_EQ(ValidateSolveRequest(request).error_message(),
            "limits.elbow_max must be finite and within [-pi, pi], got "
            "3.1415926535897936");
  request = ValidRequest();
  request.set_soften(-0.0);
  EXPECT_TRUE(ValidateSolveRequest(request).ok());
  request.mutable_stretch()->set_enabled(true);
  request.mutable_stretch()->set_max_ratio(1);
  EXPECT_TRUE(ValidateSolveRequest(request).ok());
  // A disabled Stretch is ignored, whatever its max_ratio.
  request.mutable_stretch()->set_enabled(false);
  request.mutable_stretch()->set_max_ratio(kNaN);
  request.set_soften(1);
  EXPECT_TRUE(ValidateSolveRequest(request).ok());
}

TEST(ReachOptionsValidationTest, BatchChecksThemBeforeTheTargets) {
  v1::SolveBatchRequest request = ValidBatch(3);
  request.set_target_x(1, kNaN);
  request.mutable_stretch()->set_enabled(true);
  request.mutable_stretch()->set_max_ratio(0.5);
  EXPECT_EQ(
      ValidateSolveBatchRequest(request, {.max_batch = 10}).error_message(),
      "stretch.max_ratio must be finite and >= 1, got 0.5");
  request.mutable_stretch()->set_max_ratio(2);
  EXPECT_EQ(
      ValidateSolveBatchRequest(request, {.max_batch = 10}).error_message(),
      "target_x[1] must be finite with magnitude <= 1e+300, got nan");
}

}  // namespace
}  // namespace ik::server
