// The shadow verifier on its own: sampling, the bounded queue and its drops,
// the metrics, and the replayable failure line.
#include "server/shadow/shadow_verifier.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "prometheus/registry.h"
#include "verify/logging.h"
#include "verify_suite/case_files.h"
#include "verify_suite/catalogue.h"
#include "verify_suite/in_process_source.h"
#include "verify_suite/proto_convert.h"

namespace ik::server {
namespace {

// The limb of the plain requests: upper 104, lower 185, rooted at (1, -2).
verify::Case PlainCase(double x, double y) {
  verify::Case c;
  c.limb = {{1, -2}, 104, 185};
  c.target = {x, y};
  return c;
}

// PlainCase(x, y) as a user sends it (bend and reference direction spelled
// out, as verify::ToSolveRequest does), written field by field.
v1::SolveRequest Request(double x, double y) {
  v1::SolveRequest request;
  request.mutable_limb()->mutable_root()->set_x(1);
  request.mutable_limb()->mutable_root()->set_y(-2);
  request.mutable_limb()->set_upper_length(104);
  request.mutable_limb()->set_lower_length(185);
  request.mutable_target()->set_x(x);
  request.mutable_target()->set_y(y);
  request.set_bend(v1::BEND_POSITIVE);
  request.mutable_reference_direction()->set_x(1);
  return request;
}

// The ik.v1 value of the verifier's outcome, written out case by case.
v1::Outcome ProtoOutcome(verify::Outcome outcome) {
  switch (outcome) {
    case verify::Outcome::kUnspecified:
      return v1::OUTCOME_UNSPECIFIED;
    case verify::Outcome::kReached:
      return v1::REACHED;
    case verify::Outcome::kReachedSingular:
      return v1::REACHED_SINGULAR;
    case verify::Outcome::kTooFar:
      return v1::TOO_FAR;
    case verify::Outcome::kTooClose:
      return v1::TOO_CLOSE;
    case verify::Outcome::kTargetAtRoot:
      return v1::TARGET_AT_ROOT;
    case verify::Outcome::kLimited:
      return v1::LIMITED;
  }
  return v1::OUTCOME_UNSPECIFIED;
}

// The analytic library's answer to the test's own case `c` (not to the case
// the verifier reads back from the request), as the service would send it.
v1::SolveResponse RightAnswer(const verify::Case& c) {
  const verify::Claim claim = verify::AnalyticClaim(c);
  v1::SolveResponse response;
  response.set_outcome(ProtoOutcome(claim.outcome));
  const auto fill = [](const verify::Pose& p, v1::Pose2* out) {
    out->set_shoulder_angle(p.shoulder_angle_rad);
    out->set_elbow_angle(p.elbow_angle_rad);
    out->mutable_elbow()->set_x(p.elbow->x);
    out->mutable_elbow()->set_y(p.elbow->y);
    out->mutable_end()->set_x(p.end.x);
    out->mutable_end()->set_y(p.end.y);
  };
  fill(claim.pose, response.mutable_pose());
  response.set_miss_distance(claim.miss_distance);
  if (claim.other_pose) fill(*claim.other_pose, response.mutable_other_pose());
  response.set_stretch_factor(claim.stretch_factor.value_or(1.0));
  response.set_soften_distance(claim.soften_distance.value_or(0.0));
  return response;
}

void Fill(const verify::Vec3& v, v1::Vec3* out) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}

// The analytic library's answer to a spatial case, as Solve3 sends it.
v1::Solve3Response RightAnswer3(const verify::Case3& c) {
  const verify::Claim3 claim = verify::AnalyticClaim3(c);
  v1::Solve3Response response;
  response.set_outcome(ProtoOutcome(claim.outcome));
  Fill(claim.elbow, response.mutable_elbow());
  Fill(claim.end, response.mutable_end());
  response.set_elbow_angle(claim.elbow_angle_rad);
  Fill(claim.bend_normal, response.mutable_bend_normal());
  response.set_miss_distance(claim.miss_distance);
  response.set_stretch_factor(claim.stretch_factor.value_or(1.0));
  response.set_soften_distance(claim.soften_distance.value_or(0.0));
  return response;
}

// The analytic library's answer to a joint-frame case, as SolveJoints sends
// it.
v1::SolveJointsResponse RightAnswerJoints(const verify::JointsCase& c) {
  const verify::JointsClaim claim = verify::AnalyticClaimJoints(c);
  v1::SolveJointsResponse response;
  response.set_outcome(ProtoOutcome(claim.outcome));
  const auto quat = [](const verify::Quat& q, v1::Quat* out) {
    out->set_x(q.x);
    out->set_y(q.y);
    out->set_z(q.z);
    out->set_w(q.w);
  };
  const auto frame = [](const verify::Frame3& f, v1::Frame3* out) {
    Fill(f.x_axis, out->mutable_x_axis());
    Fill(f.y_axis, out->mutable_y_axis());
    Fill(f.z_axis, out->mutable_z_axis());
    Fill(f.origin, out->mutable_origin());
  };
  quat(claim.root_correction, response.mutable_root_correction());
  quat(claim.elbow_correction, response.mutable_elbow_correction());
  quat(claim.end_correction, response.mutable_end_correction());
  Fill(claim.elbow, response.mutable_elbow());
  Fill(claim.end, response.mutable_end());
  response.set_elbow_angle(claim.elbow_angle_rad);
  response.set_miss_distance(claim.miss_distance);
  response.set_soften_distance(claim.soften_distance);
  frame(claim.root_joint, response.mutable_root_joint());
  frame(claim.elbow_joint, response.mutable_elbow_joint());
  frame(claim.end_joint, response.mutable_end_joint());
  return response;
}

double Sample(prometheus::Registry& registry, const std::string& name,
              const std::string& label_value = "") {
  for (const prometheus::MetricFamily& family : registry.Collect()) {
    if (family.name != name) continue;
    for (const prometheus::ClientMetric& m : family.metric) {
      if (!label_value.empty() &&
          (m.label.empty() || m.label[0].value != label_value)) {
        continue;
      }
      if (family.type == prometheus::MetricType::Histogram) {
        return static_cast<double>(m.histogram.sample_count);
      }
      return m.counter.value;
    }
  }
  return -1;
}

class ShadowVerifierTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { verify::InitLogging("shadow_verifier_test"); }

  ShadowVerifier::Options Logging(double fraction) {
    ShadowVerifier::Options options;
    options.sample_fraction = fraction;
    options.failure_log = [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back(line);
    };
    return options;
  }

  // Every call sampled into a queue of `queue_capacity` that nothing takes
  // from until Resume(), so what overflows it is dropped deterministically.
  ShadowVerifier::Options Paused(std::size_t queue_capacity) {
    ShadowVerifier::Options options = Logging(1.0);
    options.queue_capacity = queue_capacity;
    options.start_paused = true;
    return options;
  }

  // `verifier` dropped `count` checks, and the dropped counter says so.
  void ExpectDropped(const ShadowVerifier& verifier, std::uint64_t count) {
    EXPECT_EQ(verifier.dropped(), count);
    EXPECT_EQ(Sample(registry_, "ik_verification_dropped_total"),
              static_cast<double>(count));
  }

  std::vector<std::string> Lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

  prometheus::Registry registry_;
  std::mutex mutex_;
  std::vector<std::string> lines_;
};

TEST_F(ShadowVerifierTest, OffByDefaultButMetricsExist) {
  ShadowVerifier verifier({}, registry_);
  EXPECT_FALSE(verifier.enabled());
  verifier.MaybeVerify(Request(150, 160), RightAnswer(PlainCase(150, 160)));
  verifier.Flush();
  EXPECT_EQ(verifier.passed(), 0u);
  EXPECT_EQ(Sample(registry_, "ik_verifications_total", "pass"), 0);
  EXPECT_EQ(Sample(registry_, "ik_verifications_total", "fail"), 0);
  EXPECT_EQ(Sample(registry_, "ik_verification_dropped_total"), 0);
  EXPECT_EQ(Sample(registry_, "ik_verification_duration_seconds"), 0);
}

TEST_F(ShadowVerifierTest, RightAnswersPass) {
  ShadowVerifier verifier(Logging(1.0), registry_);
  ASSERT_TRUE(verifier.enabled());
  constexpr int kCalls = 200;
  for (int i = 0; i < kCalls; ++i) {
    const double a = 0.1 * i;
    const double x = 1 + (30 + i) * std::cos(a);
    const double y = -2 + (30 + i) * std::sin(a);
    verifier.MaybeVerify(Request(x, y), RightAnswer(PlainCase(x, y)));
  }
  verifier.Flush();
  EXPECT_EQ(verifier.passed() + verifier.dropped(), kCalls);
  EXPECT_EQ(verifier.failed(), 0u) << (Lines().empty() ? "" : Lines()[0]);
  EXPECT_EQ(Sample(registry_, "ik_verifications_total", "pass"),
            static_cast<double>(verifier.passed()));
  EXPECT_EQ(Sample(registry_, "ik_verification_duration_seconds"),
            static_cast<double>(verifier.passed()));
  EXPECT_TRUE(Lines().empty());
}

// Requests with limits, stretch or soften are verified by their own rules:
// right answers pass (no false failures), and a wrong stretch factor or a
// pose outside the limits fails.
TEST_F(ShadowVerifierTest, LimitsStretchAndSoftenAreVerified) {
  ShadowVerifier verifier(Logging(1.0), registry_);
  const std::vector<verify::NamedCase> cases = verify::ReachShapingCatalogue();
  ASSERT_FALSE(cases.empty());
  for (const verify::NamedCase& c : cases) {
    const v1::SolveRequest request = verify::ToSolveRequest(c.c);
    verifier.MaybeVerify(request, RightAnswer(c.c));
  }
  verifier.Flush();
  EXPECT_EQ(verifier.passed(), cases.size());
  EXPECT_EQ(verifier.failed(), 0u) << (Lines().empty() ? "" : Lines()[0]);

  verify::Case stretched;
  stretched.limb = {{0, 0}, 104, 185};
  stretched.target = {400, 0};
  stretched.stretch = {true, 1.5};
  const v1::SolveRequest stretch_request = verify::ToSolveRequest(stretched);
  v1::SolveResponse wrong_factor = RightAnswer(stretched);
  wrong_factor.set_stretch_factor(1.0);
  verifier.MaybeVerify(stretch_request, wrong_factor);

  verify::Case limited;
  limited.limb = {{0, 0}, 104, 185};
  limited.target = {150, 160};
  limited.limits = verify::JointLimits{-3.14, 3.14, -0.3, 0.3};
  const v1::SolveRequest limits_request = verify::ToSolveRequest(limited);
  verify::Case unlimited = limited;
  unlimited.limits.reset();
  // The unlimited answer bends by ~1.49 rad, outside [-0.3, 0.3].
  verifier.MaybeVerify(limits_request, RightAnswer(unlimited));
  verifier.Flush();
  EXPECT_EQ(verifier.failed(), 2u);
}

// Solve3 and SolveJoints answers are sampled too: the catalogues' right
// answers pass, and a wrong outcome of each fails with a line naming the RPC,
// carrying the case and the claim.
TEST_F(ShadowVerifierTest, Solve3AndSolveJointsAnswersAreVerified) {
  ShadowVerifier verifier(Logging(1.0), registry_);
  const std::vector<verify::NamedCase3> spatial = verify::Catalogue3();
  const std::vector<verify::NamedJointsCase> joints = verify::JointsCatalogue();
  ASSERT_FALSE(spatial.empty());
  ASSERT_FALSE(joints.empty());
  for (const verify::NamedCase3& c : spatial) {
    verifier.MaybeVerify(verify::ToSolve3Request(c.c), RightAnswer3(c.c));
  }
  for (const verify::NamedJointsCase& c : joints) {
    verifier.MaybeVerify(verify::ToSolveJointsRequest(c.c),
                         RightAnswerJoints(c.c));
  }
  verifier.Flush();
  EXPECT_EQ(verifier.passed(), spatial.size() + joints.size());
  EXPECT_EQ(verifier.failed(), 0u) << (Lines().empty() ? "" : Lines()[0]);

  v1::Solve3Response wrong3 = RightAnswer3(spatial[0].c);
  wrong3.set_outcome(v1::TOO_FAR);
  verifier.MaybeVerify(verify::ToSolve3Request(spatial[0].c), wrong3);
  v1::SolveJointsResponse wrong_joints = RightAnswerJoints(joints[0].c);
  wrong_joints.set_outcome(v1::TOO_CLOSE);
  verifier.MaybeVerify(verify::ToSolveJointsRequest(joints[0].c), wrong_joints);
  verifier.Flush();
  EXPECT_EQ(verifier.failed(), 2u);
  EXPECT_EQ(verifier.passed(), spatial.size() + joints.size());
  const std::vector<std::string> lines = Lines();
  ASSERT_EQ(lines.size(), 2u);
  std::vector<std::string> rpcs;
  for (const std::string& line : lines) {
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_EQ(j["event"], "ik_verification_failure");
    rpcs.push_back(j["rpc"]);
    bool named = false;
    for (const auto& f : j["failures"]) named |= f["check"] == "outcome";
    EXPECT_TRUE(named) << line;
    if (j["rpc"] == "SolveJoints") {
      EXPECT_EQ(j["claim"]["outcome"], "too_close") << line;
      EXPECT_TRUE(j.contains("joints_case")) << line;
      EXPECT_TRUE(j["joints_case"].contains("root_joint")) << line;
    } else {
      EXPECT_EQ(j["claim"]["outcome"], "too_far") << line;
      EXPECT_TRUE(j.contains("case3")) << line;
    }
  }
  std::sort(rpcs.begin(), rpcs.end());
  EXPECT_EQ(rpcs, (std::vector<std::string>{"Solve3", "SolveJoints"}));
}

// Solve3 requests with elbow_limits are sampled and judged by the limits:
// the analytic (limited) answer passes; the unlimited answer, which bends
// beyond max_angle, fails "limits" with a line carrying the limits.
TEST_F(ShadowVerifierTest, Solve3ElbowLimitsAreVerified) {
  ShadowVerifier verifier(Logging(1.0), registry_);
  verify::Case3 unlimited;
  unlimited.limb = {{1, 2, 3}, 104, 185};
  unlimited.target = {101, 122, 83};  // bends by ~1.95 rad
  unlimited.pole = {1, 2, 203};
  verify::Case3 limited = unlimited;
  limited.elbow_limits = verify::HingeLimits{0.5, 1.0};
  const v1::Solve3Request request = verify::ToSolve3Request(limited);
  ASSERT_TRUE(request.has_elbow_limits());
  const v1::Solve3Response right = RightAnswer3(limited);
  ASSERT_EQ(right.outcome(), v1::LIMITED);
  verifier.MaybeVerify(request, right);
  verifier.Flush();
  EXPECT_EQ(verifier.passed(), 1u);
  EXPECT_EQ(verifier.failed(), 0u) << (Lines().empty() ? "" : Lines()[0]);

  verifier.MaybeVerify(request, RightAnswer3(unlimited));
  verifier.Flush();
  EXPECT_EQ(verifier.passed(), 1u);
  EXPECT_EQ(verifier.failed(), 1u);
  const std::vector<std::string> lines = Lines();
  ASSERT_EQ(lines.size(), 1u);
  const nlohmann::json j = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(j["rpc"], "Solve3") << lines[0];
  bool named = false;
  for (const auto& f : j["failures"]) named |= f["check"] == "limits";
  EXPECT_TRUE(named) << lines[0];
  EXPECT_EQ(j["case3"]["elbow_limits"]["max_angle"], 1.0) << lines[0];
}

TEST_F(ShadowVerifierTest, WrongAnswerFailsAndLogsAReplayableLine) {
  ShadowVerifier verifier(Logging(1.0), registry_);
  const v1::SolveRequest request = Request(400, 30);
  v1::SolveResponse wrong = RightAnswer(PlainCase(400, 30));
  wrong.set_outcome(v1::REACHED);
  verifier.MaybeVerify(request, wrong);
  verifier.Flush();
  EXPECT_EQ(verifier.failed(), 1u);
  EXPECT_EQ(Sample(registry_, "ik_verifications_total", "fail"), 1);
  const std::vector<std::string> lines = Lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].find('\n'), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(j["event"], "ik_verification_failure");
  EXPECT_EQ(j["claim"]["outcome"], "reached");
  EXPECT_EQ(j["expected"], "too_far");
  bool named = false;
  for (const auto& f : j["failures"]) named |= f["check"] == "outcome";
  EXPECT_TRUE(named) << lines[0];
  // The line is a --cases line for the same request.
  absl::StatusOr<std::vector<verify::NamedCase>> replay =
      verify::ParseCases(lines[0], verify::CaseFormat::kAuto);
  ASSERT_TRUE(replay.ok()) << replay.status();
  ASSERT_EQ(replay->size(), 1u);
  EXPECT_EQ(verify::ToSolveRequest((*replay)[0].c).SerializeAsString(),
            request.SerializeAsString());
}

TEST_F(ShadowVerifierTest, FullQueueDropsAndCounts) {
  ShadowVerifier verifier(Paused(2), registry_);
  const v1::SolveRequest request = Request(150, 160);
  const v1::SolveResponse response = RightAnswer(PlainCase(150, 160));
  for (int i = 0; i < 5; ++i) verifier.MaybeVerify(request, response);
  ExpectDropped(verifier, 3);
  verifier.Resume();
  verifier.Flush();
  EXPECT_EQ(verifier.passed(), 2u);
}

TEST_F(ShadowVerifierTest, BatchIsSampledPerTarget) {
  ShadowVerifier verifier(Logging(1.0), registry_);
  std::vector<verify::Vec2> targets;
  for (int i = 0; i < 100; ++i) targets.push_back({-100.0 + 4 * i, 50.0});
  const verify::Limb limb{{0, 0}, 104, 185};
  const v1::SolveBatchRequest request =
      verify::ToBatchRequest(limb, verify::Bend::kNegative, 0, targets);
  v1::SolveBatchResponse response;
  for (const verify::Vec2& t : targets) {
    verify::Case c;
    c.limb = limb;
    c.target = t;
    c.bend = verify::Bend::kNegative;
    const verify::Claim claim = verify::AnalyticClaim(c);
    response.add_outcome(ProtoOutcome(claim.outcome));
    response.add_shoulder_angle(claim.pose.shoulder_angle_rad);
    response.add_elbow_angle(claim.pose.elbow_angle_rad);
    response.add_miss_distance(claim.miss_distance);
    response.add_end_x(claim.pose.end.x);
    response.add_end_y(claim.pose.end.y);
  }
  verifier.MaybeVerifyBatch(request, response);
  verifier.Flush();
  EXPECT_EQ(verifier.passed(), 100u);
  // A response shorter than its request is a wrong answer.
  response.mutable_end_y()->RemoveLast();
  verifier.MaybeVerifyBatch(request, response);
  verifier.Flush();
  EXPECT_EQ(verifier.failed(), 1u);
  // An answer that was asked for less than a pose is not sampled.
  const std::uint64_t passed = verifier.passed();
  v1::SolveBatchRequest angles_only = request;
  angles_only.clear_answer_fields();
  angles_only.add_answer_fields(v1::BATCH_ANSWER_FIELD_ANGLES);
  v1::SolveBatchResponse partial;
  partial.mutable_outcome()->CopyFrom(response.outcome());
  partial.mutable_shoulder_angle()->CopyFrom(response.shoulder_angle());
  partial.mutable_elbow_angle()->CopyFrom(response.elbow_angle());
  verifier.MaybeVerifyBatch(angles_only, partial);
  verifier.Flush();
  EXPECT_EQ(verifier.passed(), passed);
  EXPECT_EQ(verifier.failed(), 1u);
  EXPECT_EQ(verifier.dropped(), 0u);
}

TEST_F(ShadowVerifierTest, BatchOverflowingTheQueueCountsEveryDrop) {
  ShadowVerifier verifier(Paused(4), registry_);
  std::vector<verify::Vec2> targets(1000, verify::Vec2{100, 100});
  const v1::SolveBatchRequest request = verify::ToBatchRequest(
      {{0, 0}, 104, 185}, verify::Bend::kPositive, 0, targets);
  v1::SolveBatchResponse response;  // empty: wrong, but never verified here
  verifier.MaybeVerifyBatch(request, response);
  ExpectDropped(verifier, 996);
  verifier.Resume();
  verifier.Flush();
  EXPECT_EQ(verifier.failed(), 4u);
}

TEST_F(ShadowVerifierTest, SamplesTheRequestedFraction) {
  ShadowVerifier verifier(Logging(0.25), registry_);
  const v1::SolveRequest request = Request(150, 160);
  const v1::SolveResponse response = RightAnswer(PlainCase(150, 160));
  constexpr int kCalls = 4000;
  for (int i = 0; i < kCalls; ++i) verifier.MaybeVerify(request, response);
  verifier.Flush();
  const double sampled = verifier.passed() + verifier.dropped();
  // 1000 expected; 6 standard deviations is ~165.
  EXPECT_GT(sampled, 800);
  EXPECT_LT(sampled, 1200);
}

TEST_F(ShadowVerifierTest, FailureLinesAreCapped) {
  ShadowVerifier::Options options = Logging(1.0);
  options.max_logged_failures = 2;
  ShadowVerifier verifier(options, registry_);
  const v1::SolveRequest request = Request(400, 30);
  v1::SolveResponse wrong = RightAnswer(PlainCase(400, 30));
  wrong.set_miss_distance(wrong.miss_distance() + 1);
  for (int i = 0; i < 5; ++i) verifier.MaybeVerify(request, wrong);
  verifier.Flush();
  EXPECT_EQ(verifier.failed(), 5u);
  const std::vector<std::string> lines = Lines();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[2].find("ik_verification_failures_suppressed"),
            std::string::npos);
}

TEST_F(ShadowVerifierTest, ManyProducersNeverBlock) {
  ShadowVerifier::Options options = Logging(1.0);
  options.queue_capacity = 64;
  ShadowVerifier verifier(options, registry_);
  const v1::SolveRequest request = Request(150, 160);
  const v1::SolveResponse response = RightAnswer(PlainCase(150, 160));
  std::vector<std::thread> threads;
  constexpr int kThreads = 4;
  constexpr int kCallsEach = 2000;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < kCallsEach; ++i)
        verifier.MaybeVerify(request, response);
    });
  }
  for (std::thread& t : threads) t.join();
  verifier.Flush();
  EXPECT_EQ(verifier.passed() + verifier.dropped(), kThreads * kCallsEach);
  EXPECT_EQ(verifier.failed(), 0u);
}

}  // namespace
}  // namespace ik::server
