// `ik solve` and `ik batch` with --limits, --stretch and --soften: the real
// binary as a child process against a live ikd, answers checked against
// direct gRPC calls with the same options; plus the flag parser.
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/reach_shaping_flags.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "tests/client_fixture.h"

namespace ik::client {
namespace {

using ik::testing::IkClientFixture;
using ik::testing::Lines;
using ik::testing::NumberAfter;
using ik::testing::ProcessResult;
using ik::testing::SplitCsv;

constexpr double kPi = std::numbers::pi;

ReachShapingFlags Given(std::string limits, std::string stretch,
                        std::string soften) {
  ReachShapingFlags flags;
  flags.limits = limits;
  flags.stretch = stretch;
  flags.soften = soften;
  flags.limits_given = !limits.empty();
  flags.stretch_given = !stretch.empty();
  flags.soften_given = !soften.empty();
  return flags;
}

TEST(ReachOptionsTest, ParsesRadiansAndDegrees) {
  const auto rad =
      ParseReachShaping(Given("-1, 2,-0.5,1.5", "", ""), AngleUnit::kRadians);
  ASSERT_TRUE(rad.ok()) << rad.status().message();
  EXPECT_TRUE(rad.value().has_limits);
  EXPECT_EQ(rad.value().shoulder_min_rad, -1.0);
  EXPECT_EQ(rad.value().shoulder_max_rad, 2.0);
  EXPECT_EQ(rad.value().elbow_min_rad, -0.5);
  EXPECT_EQ(rad.value().elbow_max_rad, 1.5);
  EXPECT_FALSE(rad.value().stretch);
  EXPECT_EQ(rad.value().soften, 0.0);
  // +-180 degrees is exactly +-pi, so the server's [-pi, pi] accepts it.
  const auto deg =
      ParseReachShaping(Given("-180,180,-90,45", "", ""), AngleUnit::kDegrees);
  ASSERT_TRUE(deg.ok()) << deg.status().message();
  EXPECT_EQ(deg.value().shoulder_min_rad, -kPi);
  EXPECT_EQ(deg.value().shoulder_max_rad, kPi);
  EXPECT_EQ(deg.value().elbow_min_rad, -kPi / 2);
  EXPECT_NEAR(deg.value().elbow_max_rad, kPi / 4, 1e-16);
  const auto shaped =
      ParseReachShaping(Given("", "1.5", "0.25"), AngleUnit::kRadians);
  ASSERT_TRUE(shaped.ok()) << shaped.status().message();
  EXPECT_FALSE(shaped.value().has_limits);
  EXPECT_TRUE(shaped.value().stretch);
  EXPECT_EQ(shaped.value().stretch_max_ratio, 1.5);
  EXPECT_EQ(shaped.value().soften, 0.25);
}

TEST(ReachOptionsTest, BadTextNamesTheFlagAndTheValue) {
  struct Case {
    ReachShapingFlags flags;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{
           {Given("1,2,3", "", ""),
            "--limits: expected SMIN,SMAX,EMIN,EMAX (four finite numbers, "
            "radians), got '1,2,3'"},
           {Given("1,2,3,4,5", "", ""),
            "--limits: expected SMIN,SMAX,EMIN,EMAX (four finite numbers, "
            "radians), got '1,2,3,4,5'"},
           {Given("0,0,nan,1", "", ""),
            "--limits: expected SMIN,SMAX,EMIN,EMAX (four finite numbers, "
            "radians), got '0,0,nan,1'"},
           {Given("a,b,c,d", "", ""),
            "--limits: expected SMIN,SMAX,EMIN,EMAX (four finite numbers, "
            "radians), got 'a,b,c,d'"},
           {Given("", "x", ""), "--stretch: expected a finite number, got 'x'"},
           {Given("", "inf", ""),
            "--stretch: expected a finite number, got 'inf'"},
           {Given("", "", "1e999"),
            "--soften: expected a finite number, got '1e999'"}}) {
    const auto result = ParseReachShaping(c.flags, AngleUnit::kRadians);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(result.status().message(), c.message);
  }
  ReachShapingFlags empty_limits;
  empty_limits.limits_given = true;  // --limits ''
  EXPECT_FALSE(ParseReachShaping(empty_limits, AngleUnit::kDegrees).ok());
}

// The limb of every test: upper 104, lower 185, root at the origin.
class IkClientLimitsTest : public IkClientFixture {
 protected:
  // `ik solve` of target (x, y) with `extra` flags.
  ProcessResult Solve(double x, double y, std::vector<std::string> extra) {
    std::vector<std::string> args = {"solve", "--upper",  "104",      "--lower",
                                     "185",   "--target", Point(x, y)};
    args.insert(args.end(), extra.begin(), extra.end());
    return Ik(args);
  }

  static std::string Point(double x, double y) {
    std::ostringstream out;
    out.precision(17);
    out << x << "," << y;
    return out.str();
  }

  static ik::v1::SolveRequest Request(double x, double y) {
    ik::v1::SolveRequest request;
    request.mutable_limb()->set_upper_length(104);
    request.mutable_limb()->set_lower_length(185);
    request.mutable_target()->set_x(x);
    request.mutable_target()->set_y(y);
    request.set_bend(ik::v1::BEND_POSITIVE);
    request.mutable_reference_direction()->set_x(1);
    return request;
  }

  static void SetLimits(ik::v1::SolveRequest* r, double a, double b, double c,
                        double d) {
    r->mutable_limits()->set_shoulder_min(a);
    r->mutable_limits()->set_shoulder_max(b);
    r->mutable_limits()->set_elbow_min(c);
    r->mutable_limits()->set_elbow_max(d);
  }

  // `ik solve ... --json` parsed; equal to `expected` field for field.
  void ExpectJsonEquals(const ProcessResult& r,
                        const ik::v1::SolveResponse& expected) {
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    ik::v1::SolveResponse parsed;
    ASSERT_TRUE(
        google::protobuf::util::JsonStringToMessage(r.stdout_text, &parsed)
            .ok())
        << r.stdout_text;
    EXPECT_TRUE(
        google::protobuf::util::MessageDifferencer::Equals(parsed, expected))
        << r.stdout_text << "\nexpected " << expected.DebugString();
  }
};

TEST_F(IkClientLimitsTest, SolveLimitsTextAndJson) {
  // The elbow may bend at most 0.3 rad either way: (150, 160) is LIMITED.
  ik::v1::SolveRequest request = Request(150, 160);
  SetLimits(&request, -kPi, kPi, -0.3, 0.3);
  const ik::v1::SolveResponse direct = DirectSolve(request);
  ASSERT_EQ(direct.outcome(), ik::v1::LIMITED);
  const ProcessResult text = Solve(150, 160,
                                   {"--limits",
                                    "-3.141592653589793,3.141592653589793,"
                                    "-0.3,0.3"});
  ASSERT_EQ(text.exit_code, 0) << text.stderr_text;
  EXPECT_EQ(Lines(text.stdout_text)[0], "outcome:          LIMITED");
  EXPECT_EQ(NumberAfter(text.stdout_text, "shoulder_angle:"),
            direct.pose().shoulder_angle());
  EXPECT_EQ(NumberAfter(text.stdout_text, "elbow_angle:"),
            direct.pose().elbow_angle());
  EXPECT_EQ(NumberAfter(text.stdout_text, "miss_distance:"),
            direct.miss_distance());
  EXPECT_EQ(text.stdout_text.find("stretch_factor"), std::string::npos);
  EXPECT_EQ(text.stdout_text.find("soften_distance"), std::string::npos);
  EXPECT_EQ(text.stdout_text.find("other_pose"), std::string::npos);
  ExpectJsonEquals(
      Solve(150, 160,
            {"--limits", "-3.141592653589793,3.141592653589793,-0.3,0.3",
             "--json"}),
      direct);
}

TEST_F(IkClientLimitsTest, SolveLimitsInDegrees) {
  ik::v1::SolveRequest request = Request(150, 160);
  SetLimits(&request, -kPi, kPi, -20.0 / 180 * kPi, 20.0 / 180 * kPi);
  const ik::v1::SolveResponse direct = DirectSolve(request);
  ASSERT_EQ(direct.outcome(), ik::v1::LIMITED);
  const ProcessResult r =
      Solve(150, 160, {"--limits", "-180,180,-20,20", "--degrees"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(Lines(r.stdout_text)[0], "outcome:          LIMITED");
  EXPECT_NEAR(NumberAfter(r.stdout_text, "elbow_angle:"),
              direct.pose().elbow_angle() * 180 / kPi, 1e-9);
  EXPECT_NE(r.stdout_text.find(" deg\n"), std::string::npos);
  EXPECT_EQ(NumberAfter(r.stdout_text, "miss_distance:"),
            direct.miss_distance());
}

TEST_F(IkClientLimitsTest, SolveStretchShowsTheFactor) {
  ik::v1::SolveRequest request = Request(400, 0);
  request.mutable_stretch()->set_enabled(true);
  request.mutable_stretch()->set_max_ratio(1.5);
  const ik::v1::SolveResponse direct = DirectSolve(request);
  ASSERT_EQ(direct.outcome(), ik::v1::REACHED_SINGULAR);
  ASSERT_GT(direct.stretch_factor(), 1.0);
  const ProcessResult text = Solve(400, 0, {"--stretch", "1.5"});
  ASSERT_EQ(text.exit_code, 0) << text.stderr_text;
  EXPECT_EQ(Lines(text.stdout_text)[0], "outcome:          REACHED_SINGULAR");
  EXPECT_NE(text.stdout_text.find("stretch_factor:   "), std::string::npos);
  EXPECT_EQ(NumberAfter(text.stdout_text, "stretch_factor:"),
            direct.stretch_factor());
  EXPECT_EQ(text.stdout_text.find("soften_distance"), std::string::npos);
  ExpectJsonEquals(Solve(400, 0, {"--stretch", "1.5", "--json"}), direct);
  // Without --stretch, no stretch_factor line.
  const ProcessResult plain = Solve(400, 0, {});
  ASSERT_EQ(plain.exit_code, 0);
  EXPECT_EQ(plain.stdout_text.find("stretch_factor"), std::string::npos);
}

TEST_F(IkClientLimitsTest, SolveSoftenShowsTheSoftenDistance) {
  ik::v1::SolveRequest request = Request(280, 0);
  request.set_soften(0.2);
  const ik::v1::SolveResponse direct = DirectSolve(request);
  ASSERT_GT(direct.soften_distance(), 0.0);
  const ProcessResult text = Solve(280, 0, {"--soften", "0.2"});
  ASSERT_EQ(text.exit_code, 0) << text.stderr_text;
  EXPECT_EQ(NumberAfter(text.stdout_text, "soften_distance:"),
            direct.soften_distance());
  EXPECT_EQ(NumberAfter(text.stdout_text, "miss_distance:"),
            direct.miss_distance());
  EXPECT_EQ(text.stdout_text.find("stretch_factor"), std::string::npos);
  ExpectJsonEquals(Solve(280, 0, {"--soften", "0.2", "--json"}), direct);
}

TEST_F(IkClientLimitsTest, BatchCsvGainsTheStretchColumn) {
  const std::vector<std::pair<double, double>> targets = {
      {150, 160}, {400, 0}, {0, 1000}};
  std::string input = "x,y\n";
  for (auto [x, y] : targets) input += Point(x, y) + "\n";
  const ProcessResult r = Ik({"batch", "--upper", "104", "--lower", "185",
                              "--in", "-", "--out", "-", "--stretch", "1.5"},
                             input);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::vector<std::string> lines = Lines(r.stdout_text);
  ASSERT_EQ(lines.size(), targets.size() + 1) << r.stdout_text;
  EXPECT_EQ(lines[0],
            "x,y,outcome,shoulder_angle,elbow_angle,miss_distance,end_x,end_y,"
            "stretch_factor");
  for (std::size_t i = 0; i < targets.size(); ++i) {
    ik::v1::SolveRequest request = Request(targets[i].first, targets[i].second);
    request.clear_reference_direction();
    request.mutable_stretch()->set_enabled(true);
    request.mutable_stretch()->set_max_ratio(1.5);
    const ik::v1::SolveResponse direct = DirectSolve(request);
    const std::vector<std::string> f = SplitCsv(lines[i + 1]);
    ASSERT_EQ(f.size(), 9u) << lines[i + 1];
    EXPECT_EQ(f[2], ik::v1::Outcome_Name(direct.outcome()));
    // With stretch on, the batch is the scalar solver: exactly equal.
    EXPECT_EQ(std::stod(f[3]), direct.pose().shoulder_angle());
    EXPECT_EQ(std::stod(f[5]), direct.miss_distance());
    EXPECT_EQ(std::stod(f[8]), direct.stretch_factor());
  }
  EXPECT_EQ(SplitCsv(lines[3])[8], "1.5");  // Capped at max_ratio.
}

TEST_F(IkClientLimitsTest, BatchJsonlGainsTheSoftenKeyAndLimitsApply) {
  const ProcessResult soft =
      Ik({"batch", "--upper", "104", "--lower", "185", "--in", "-", "--out",
          "-", "--format", "jsonl", "--soften", "0.3"},
         "{\"x\": 280, \"y\": 0}\n{\"x\": 10, \"y\": 100}\n");
  ASSERT_EQ(soft.exit_code, 0) << soft.stderr_text;
  const std::vector<std::string> lines = Lines(soft.stdout_text);
  ASSERT_EQ(lines.size(), 2u);
  ik::v1::SolveRequest request = Request(280, 0);
  request.set_soften(0.3);
  const nlohmann::json first = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(first["soften_distance"].get<double>(),
            DirectSolve(request).soften_distance());
  EXPECT_FALSE(first.contains("stretch_factor"));
  EXPECT_EQ(nlohmann::json::parse(lines[1])["soften_distance"].get<double>(),
            0.0);

  const ProcessResult limited =
      Ik({"batch", "--upper", "104", "--lower", "185", "--in", "-", "--out",
          "-", "--limits", "-3,3,-0.3,0.3"},
         "x,y\n150,160\n");
  ASSERT_EQ(limited.exit_code, 0) << limited.stderr_text;
  const std::vector<std::string> rows = Lines(limited.stdout_text);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0],
            "x,y,outcome,shoulder_angle,elbow_angle,miss_distance,end_x,end_y");
  ik::v1::SolveRequest limited_request = Request(150, 160);
  SetLimits(&limited_request, -3, 3, -0.3, 0.3);
  const ik::v1::SolveResponse direct = DirectSolve(limited_request);
  const std::vector<std::string> f = SplitCsv(rows[1]);
  ASSERT_EQ(f.size(), 8u);
  EXPECT_EQ(f[2], "LIMITED");
  EXPECT_EQ(std::stod(f[4]), direct.pose().elbow_angle());
  EXPECT_EQ(std::stod(f[5]), direct.miss_distance());
}

TEST_F(IkClientLimitsTest, BadFlagTextExitsTwoNamingTheFlag) {
  struct Case {
    std::vector<std::string> flags;
    std::string message;
  };
  for (const std::string command : {"solve", "batch"}) {
    for (const Case& c : std::vector<Case>{
             {{"--limits", "1,2,3"},
              "ik: --limits: expected SMIN,SMAX,EMIN,EMAX (four finite "
              "numbers, radians), got '1,2,3'\n"},
             {{"--limits", "0,1,x,1"},
              "ik: --limits: expected SMIN,SMAX,EMIN,EMAX (four finite "
              "numbers, radians), got '0,1,x,1'\n"},
             {{"--stretch", "big"},
              "ik: --stretch: expected a finite number, got 'big'\n"},
             {{"--soften", "nan"},
              "ik: --soften: expected a finite number, got 'nan'\n"}}) {
      std::vector<std::string> args = {command, "--upper", "104", "--lower",
                                       "185"};
      if (command == "solve") {
        args.insert(args.end(), {"--target", "1,1"});
      } else {
        args.insert(args.end(), {"--in", "-", "--out", "-"});
      }
      args.insert(args.end(), c.flags.begin(), c.flags.end());
      const ProcessResult r = Ik(args, "x,y\n1,1\n");
      EXPECT_EQ(r.exit_code, 2) << command << " " << c.flags[0];
      EXPECT_EQ(r.stderr_text, c.message);
      EXPECT_EQ(r.stdout_text, "");
    }
  }
  const ProcessResult degrees = Solve(1, 1, {"--limits", "1,2", "--degrees"});
  EXPECT_EQ(degrees.exit_code, 2);
  EXPECT_EQ(degrees.stderr_text,
            "ik: --limits: expected SMIN,SMAX,EMIN,EMAX (four finite numbers, "
            "degrees), got '1,2'\n");
}

// Ranges and combinations are the server's to check: exit 1 with its
// message.
TEST_F(IkClientLimitsTest, OutOfRangeValuesExitOneWithTheServersMessage) {
  struct Case {
    std::vector<std::string> flags;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{
           {{"--soften", "1.5"}, "soften must be in [0, 1], got 1.5"},
           {{"--stretch", "0.5"},
            "stretch.max_ratio must be finite and >= 1, got 0.5"},
           {{"--limits", "1,0.5,0,1"},
            "limits.shoulder_min must be <= limits.shoulder_max, got 1 > 0.5"},
           {{"--limits", "0,4,0,1"},
            "limits.shoulder_max must be finite and within [-pi, pi], got 4"},
           {{"--limits", "0,1,0,1", "--soften", "0.2"},
            "limits cannot be combined with soften, got soften 0.2"},
           {{"--stretch", "2", "--soften", "0.2"},
            "stretch cannot be combined with soften, got soften 0.2"}}) {
    const ProcessResult r = Solve(100, 100, c.flags);
    EXPECT_EQ(r.exit_code, 1) << c.flags[0];
    EXPECT_EQ(r.stderr_text,
              "ik: Solve failed: INVALID_ARGUMENT: " + c.message + "\n");
    std::vector<std::string> args = {
        "batch", "--upper", "104", "--lower", "185", "--in", "-", "--out", "-"};
    args.insert(args.end(), c.flags.begin(), c.flags.end());
    const ProcessResult batch = Ik(args, "x,y\n1,1\n");
    EXPECT_EQ(batch.exit_code, 1) << c.flags[0];
    EXPECT_EQ(batch.stderr_text,
              "ik: SolveBatch failed: INVALID_ARGUMENT: " + c.message + "\n");
  }
}

TEST_F(IkClientLimitsTest, HelpDocumentsTheNewFlags) {
  for (const std::string command : {"solve", "batch"}) {
    const ProcessResult r = Ik({command, "--help"});
    EXPECT_EQ(r.exit_code, 0);
    for (const char* flag : {"--limits", "--stretch", "--soften"}) {
      EXPECT_NE(r.stdout_text.find(flag), std::string::npos)
          << command << " " << flag;
    }
  }
}

}  // namespace
}  // namespace ik::client
