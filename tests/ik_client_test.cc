// The `ik` client as a user runs it: the real binary as a child process
// against a live ikd, with answers checked against direct gRPC calls. A few
// library-level checks of ik::client (parsing, formatting) come first.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/batch_io.h"
#include "client/format.h"
#include "client/load.h"
#include "client/options.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "tests/client_fixture.h"

namespace ik::client {
namespace {

using ik::testing::DeadPort;
using ik::testing::FileExists;
using ik::testing::IkClientFixture;
using ik::testing::Lines;
using ik::testing::NumberAfter;
using ik::testing::ProcessResult;
using ik::testing::ReadFile;
using ik::testing::SplitCsv;

// The classic triangle: upper 104, lower 185, target (225, 0).
constexpr double kUpper = 104.0;
constexpr double kLower = 185.0;
constexpr double kShoulderOffset = 0.9502;  // Rad, from the target.
constexpr double kInteriorElbow = 1.7164;   // Rad, inside the triangle.
constexpr double kAngleTolerance = 1e-4;    // The constants' rounding.
constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

// Targets covering every outcome: reached, far, close, at the root, singular.
const std::vector<Point2>& MixedTargets() {
  static const std::vector<Point2> targets = {
      {225, 0}, {150, 160}, {-100, 50}, {400, 0},       {10, 10},
      {0, 0},   {289, 0},   {0, -81},   {-0.125, 1e-3}, {3e2, -7.5}};
  return targets;
}

// ---------------------------------------------------------------------------
// Library checks.

TEST(IkClientOptionsTest, ParsesPointsAndRejectsNonFiniteOrJunk) {
  const auto ok = ParsePoint("--target", " 150 , -1.5e2 ");
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(ok.value().x, 150.0);
  EXPECT_EQ(ok.value().y, -150.0);
  for (const char* bad :
       {"1,x", "1", "1,2,3", "nan,0", "0,inf", ",", "1e999,0", ""}) {
    const auto result = ParsePoint("--target", bad);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument)
        << bad;
    EXPECT_NE(result.status().message().find("--target"), std::string::npos);
    EXPECT_NE(result.status().message().find(std::string("'") + bad + "'"),
              std::string::npos)
        << result.status().message();
  }
}

TEST(IkClientOptionsTest, ParsesDurations) {
  const auto max = kMaxLoadDuration;
  EXPECT_EQ(ParseDuration("--duration", "500ms", max).value().count(), 500);
  EXPECT_EQ(ParseDuration("--duration", "10s", max).value().count(), 10000);
  EXPECT_EQ(ParseDuration("--duration", "1.5s", max).value().count(), 1500);
  EXPECT_EQ(ParseDuration("--duration", "1m", max).value().count(), 60000);
  EXPECT_EQ(ParseDuration("--duration", "10m", max).value().count(), 600000);
  for (const char* bad :
       {"10", "0s", "-1s", "11m", "1h", "s", "abc", "0.1ms"}) {
    const auto result = ParseDuration("--duration", bad, max);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument)
        << bad;
    EXPECT_NE(result.status().message().find("--duration"), std::string::npos);
  }
}

TEST(IkClientFormatTest, NumbersRoundTripExactly) {
  for (const double value :
       {0.1, -0.9501777919548339, 1e-300, 225.0, 1.0 / 3.0, 6.02214076e23}) {
    EXPECT_EQ(std::stod(FormatNumber(value)), value) << FormatNumber(value);
  }
  EXPECT_EQ(FormatNumber(225.0), "225");
}

TEST(IkClientBatchIoTest, CsvErrorsNameTheLineAndTheValue) {
  struct Case {
    const char* input;
    const char* expected;
  };
  for (const Case& c : std::vector<Case>{
           {"x,y\n1,2\n3,abc\n", "line 3: bad y value 'abc'"},
           {"x,y\r\n1,2\r\n\r\nnan,4\r\n", "line 4: bad x value 'nan'"},
           {"x,y\n1,2,3\n", "line 2: expected two values x,y, got '1,2,3'"},
           {"a,b\n1,2\n", "line 1: expected the header row x,y, got 'a,b'"},
           {"", "line 1: expected the header row x,y"}}) {
    std::istringstream in(c.input);
    const auto result = ReadTargets(in, BatchFormat::kCsv);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument)
        << c.input;
    EXPECT_NE(result.status().message().find(c.expected), std::string::npos)
        << result.status().message();
  }
  std::istringstream good("x,y\r\n1,2\n\n -3.5 , 4e1\n");
  const auto result = ReadTargets(good, BatchFormat::kCsv);
  ASSERT_TRUE(result.ok()) << result.status().message();
  ASSERT_EQ(result.value().size(), 2u);
  EXPECT_EQ(result.value()[1].x, -3.5);
  EXPECT_EQ(result.value()[1].y, 40.0);
}

TEST(IkClientLoadTest, TargetSpreadCoversEveryRegion) {
  const LimbOptions limb = DefaultLoadLimb();
  int too_close = 0, reachable = 0, too_far = 0;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    const Point2 t = LoadTarget(limb, i);
    const double d = std::hypot(t.x, t.y);
    if (d < kLower - kUpper) {
      ++too_close;
    } else if (d > kUpper + kLower) {
      ++too_far;
    } else {
      ++reachable;
    }
    const Point2 again = LoadTarget(limb, i);
    EXPECT_EQ(again.x, t.x);  // Deterministic.
  }
  EXPECT_GT(too_close, 100);
  EXPECT_GT(too_far, 100);
  EXPECT_GT(reachable, 400);
}

// ---------------------------------------------------------------------------
// The binary against a live server.

class IkClientTest : public IkClientFixture {
 protected:
  using IkClientFixture::DirectSolve;

  // A direct Solve of (x, y) for the classic limb, as the reference for the
  // client's output.
  ik::v1::SolveResponse DirectSolve(double x, double y,
                                    ik::v1::Bend bend = ik::v1::BEND_POSITIVE) {
    ik::v1::SolveRequest request;
    request.mutable_limb()->set_upper_length(kUpper);
    request.mutable_limb()->set_lower_length(kLower);
    request.mutable_target()->set_x(x);
    request.mutable_target()->set_y(y);
    request.set_bend(bend);
    return DirectSolve(request);
  }

  // Checks one batch result against a direct Solve of its target.
  void ExpectMatchesDirectSolve(const Point2& target,
                                const std::string& outcome, double shoulder,
                                double elbow, double miss, double end_x,
                                double end_y) {
    const ik::v1::SolveResponse direct = DirectSolve(target.x, target.y);
    SCOPED_TRACE("target " + FormatNumber(target.x) + "," +
                 FormatNumber(target.y));
    EXPECT_EQ(outcome, ik::v1::Outcome_Name(direct.outcome()));
    EXPECT_NEAR(shoulder, direct.pose().shoulder_angle(), 1e-12);
    EXPECT_NEAR(elbow, direct.pose().elbow_angle(), 1e-12);
    EXPECT_NEAR(miss, direct.miss_distance(), 1e-9);
    EXPECT_NEAR(end_x, direct.pose().end().x(), 1e-9);
    EXPECT_NEAR(end_y, direct.pose().end().y(), 1e-9);
  }

  static std::string CsvTargets(const std::vector<Point2>& targets) {
    std::string csv = "x,y\n";
    for (const Point2& t : targets) {
      csv += FormatNumber(t.x) + "," + FormatNumber(t.y) + "\n";
    }
    return csv;
  }

  // Checks CSV batch output against direct solves of `targets`, in order.
  void ExpectCsvResults(const std::string& output,
                        const std::vector<Point2>& targets) {
    const std::vector<std::string> lines = Lines(output);
    ASSERT_EQ(lines.size(), targets.size() + 1) << output;
    EXPECT_EQ(lines[0],
              "x,y,outcome,shoulder_angle,elbow_angle,miss_distance,end_x,"
              "end_y");
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const std::vector<std::string> f = SplitCsv(lines[i + 1]);
      ASSERT_EQ(f.size(), 8u) << lines[i + 1];
      EXPECT_EQ(std::stod(f[0]), targets[i].x);  // Input order kept.
      EXPECT_EQ(std::stod(f[1]), targets[i].y);
      ExpectMatchesDirectSolve(targets[i], f[2], std::stod(f[3]),
                               std::stod(f[4]), std::stod(f[5]),
                               std::stod(f[6]), std::stod(f[7]));
    }
  }
};

TEST_F(IkClientTest, SolveTextShowsTheClassicTriangle) {
  const ProcessResult r =
      Ik({"solve", "--upper", "104", "--lower", "185", "--target", "225,0"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::string& out = r.stdout_text;
  EXPECT_NE(out.find("outcome:          REACHED\n"), std::string::npos) << out;
  const std::size_t other = out.find("other_pose");
  ASSERT_NE(other, std::string::npos) << out;
  // Positive bend: shoulder = target angle (0) - 0.9502, elbow = pi - 1.7164.
  const double shoulder = NumberAfter(out, "shoulder_angle:");
  const double elbow = NumberAfter(out, "elbow_angle:");
  EXPECT_NEAR(shoulder, -kShoulderOffset, kAngleTolerance);
  EXPECT_NEAR(elbow, std::numbers::pi - kInteriorElbow, kAngleTolerance);
  EXPECT_NE(out.find("shoulder_angle: " + FormatNumber(shoulder) + " rad\n"),
            std::string::npos);
  EXPECT_NEAR(NumberAfter(out, "shoulder_angle:", other), kShoulderOffset,
              kAngleTolerance);
  EXPECT_NEAR(NumberAfter(out, "elbow_angle:", other),
              -(std::numbers::pi - kInteriorElbow), kAngleTolerance);

  // Full precision: the printed numbers are exactly the server's.
  const ik::v1::SolveResponse direct = DirectSolve(225, 0);
  EXPECT_EQ(shoulder, direct.pose().shoulder_angle());
  EXPECT_EQ(elbow, direct.pose().elbow_angle());
  EXPECT_EQ(NumberAfter(out, "miss_distance:"), direct.miss_distance());
  EXPECT_NE(
      out.find("elbow:          (" + FormatNumber(direct.pose().elbow().x()) +
               ", " + FormatNumber(direct.pose().elbow().y()) + ")"),
      std::string::npos)
      << out;
  EXPECT_NE(
      out.find("end:            (" + FormatNumber(direct.pose().end().x()) +
               ", " + FormatNumber(direct.pose().end().y()) + ")"),
      std::string::npos)
      << out;
}

TEST_F(IkClientTest, SolveNegativeBendAndRootAreSent) {
  const ProcessResult r =
      Ik({"solve", "--upper", "104", "--lower", "185", "--target", "235,-10",
          "--root", "10,-10", "--bend", "negative"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NEAR(NumberAfter(r.stdout_text, "shoulder_angle:"), kShoulderOffset,
              kAngleTolerance);
  EXPECT_NEAR(NumberAfter(r.stdout_text, "elbow_angle:"),
              -(std::numbers::pi - kInteriorElbow), kAngleTolerance);
}

TEST_F(IkClientTest, SolveOmitsTheOtherPoseWhenAbsent) {
  const ProcessResult r =
      Ik({"solve", "--upper", "104", "--lower", "185", "--target", "400,0"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("outcome:          TOO_FAR"), std::string::npos);
  EXPECT_EQ(r.stdout_text.find("other_pose"), std::string::npos);
  EXPECT_EQ(NumberAfter(r.stdout_text, "miss_distance:"), 111.0);
}

TEST_F(IkClientTest, SolveJsonIsTheCanonicalProtoJson) {
  const ProcessResult r = Ik({"solve", "--upper", "104", "--lower", "185",
                              "--target", "225,0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  ik::v1::SolveResponse parsed;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(r.stdout_text, &parsed).ok())
      << r.stdout_text;
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(
      parsed, DirectSolve(225, 0)))
      << r.stdout_text;
  EXPECT_NE(r.stdout_text.find("\"outcome\":\"REACHED\""), std::string::npos);

  // Zero primitive fields are printed too.
  const ProcessResult far = Ik({"solve", "--upper", "104", "--lower", "185",
                                "--target", "400,0", "--json"});
  ASSERT_EQ(far.exit_code, 0) << far.stderr_text;
  const nlohmann::json json = nlohmann::json::parse(far.stdout_text);
  EXPECT_EQ(json["outcome"], "TOO_FAR");
  EXPECT_EQ(json["pose"]["elbowAngle"], 0.0);
  EXPECT_EQ(json["pose"]["end"]["y"], 0.0);
  EXPECT_EQ(json["missDistance"], 111.0);
  EXPECT_FALSE(json.contains("otherPose"));
}

TEST_F(IkClientTest, SolveDegreesConvertsTextAndJson) {
  const ik::v1::SolveResponse direct = DirectSolve(150, 160);
  const ProcessResult text = Ik({"solve", "--upper", "104", "--lower", "185",
                                 "--target", "150,160", "--degrees"});
  ASSERT_EQ(text.exit_code, 0) << text.stderr_text;
  EXPECT_NE(text.stdout_text.find(" deg\n"), std::string::npos);
  EXPECT_EQ(text.stdout_text.find(" rad\n"), std::string::npos);
  EXPECT_NEAR(NumberAfter(text.stdout_text, "shoulder_angle:"),
              direct.pose().shoulder_angle() * kDegreesPerRadian, 1e-9);
  EXPECT_NEAR(NumberAfter(text.stdout_text, "elbow_angle:"),
              direct.pose().elbow_angle() * kDegreesPerRadian, 1e-9);

  const ProcessResult json = Ik({"solve", "--upper", "104", "--lower", "185",
                                 "--target", "150,160", "--degrees", "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.stderr_text;
  ik::v1::SolveResponse parsed;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(json.stdout_text, &parsed)
          .ok());
  EXPECT_NEAR(parsed.pose().shoulder_angle(),
              direct.pose().shoulder_angle() * kDegreesPerRadian, 1e-9);
  EXPECT_NEAR(parsed.other_pose().elbow_angle(),
              direct.other_pose().elbow_angle() * kDegreesPerRadian, 1e-9);
  EXPECT_EQ(parsed.pose().end().x(), direct.pose().end().x());  // Not angles.
}

TEST_F(IkClientTest, ServerValidationErrorExitsOneWithTheServersMessage) {
  const ProcessResult r =
      Ik({"solve", "--upper", "-1", "--lower", "185", "--target", "225,0"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.stdout_text, "");
  EXPECT_EQ(r.stderr_text.rfind("ik: Solve failed: INVALID_ARGUMENT: ", 0), 0u)
      << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("limb.upper_length"), std::string::npos);
  EXPECT_EQ(Lines(r.stderr_text).size(), 1u) << r.stderr_text;

  const ProcessResult batch = Ik(
      {"batch", "--upper", "104", "--lower", "-185", "--in", "-", "--out", "-"},
      "x,y\n1,2\n");
  EXPECT_EQ(batch.exit_code, 1);
  EXPECT_EQ(
      batch.stderr_text.rfind("ik: SolveBatch failed: INVALID_ARGUMENT: ", 0),
      0u)
      << batch.stderr_text;
  EXPECT_NE(batch.stderr_text.find("limb.lower_length"), std::string::npos);
}

TEST_F(IkClientTest, BatchCsvFileRoundTripMatchesDirectSolves) {
  const std::string in = TempPath("in.csv");
  const std::string out = TempPath("out.csv");
  std::ofstream(in) << CsvTargets(MixedTargets());
  // Chunks of 3 over 10 targets: four SolveBatch calls, order kept.
  const ProcessResult r = Ik({"batch", "--upper", "104", "--lower", "185",
                              "--in", in, "--out", out, "--chunk-size", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "");
  ExpectCsvResults(ReadFile(out), MixedTargets());
  std::remove(in.c_str());
  std::remove(out.c_str());
}

TEST_F(IkClientTest, BatchJsonlRoundTripMatchesDirectSolves) {
  std::string input;
  for (const Point2& t : MixedTargets()) {
    input += nlohmann::json{{"x", t.x}, {"y", t.y}}.dump() + "\n";
  }
  const std::string in = TempPath("in.jsonl");
  const std::string out = TempPath("out.jsonl");
  std::ofstream(in) << input;
  const ProcessResult r =
      Ik({"batch", "--upper", "104", "--lower", "185", "--in", in, "--out", out,
          "--format", "jsonl", "--chunk-size", "4"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::vector<std::string> lines = Lines(ReadFile(out));
  ASSERT_EQ(lines.size(), MixedTargets().size());
  const std::vector<std::string> keys = {"x",           "y",
                                         "outcome",     "shoulder_angle",
                                         "elbow_angle", "miss_distance",
                                         "end_x",       "end_y"};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto row = nlohmann::ordered_json::parse(lines[i]);
    std::vector<std::string> row_keys;
    for (const auto& [key, value] : row.items()) row_keys.push_back(key);
    EXPECT_EQ(row_keys, keys) << lines[i];
    EXPECT_EQ(row["x"].get<double>(), MixedTargets()[i].x);
    EXPECT_EQ(row["y"].get<double>(), MixedTargets()[i].y);
    ExpectMatchesDirectSolve(
        MixedTargets()[i], row["outcome"].get<std::string>(),
        row["shoulder_angle"].get<double>(), row["elbow_angle"].get<double>(),
        row["miss_distance"].get<double>(), row["end_x"].get<double>(),
        row["end_y"].get<double>());
  }
  std::remove(in.c_str());
  std::remove(out.c_str());
}

// --answer-fields keeps x,y,outcome and the named columns, in the full
// output's order and with its exact values; repeats and order do not matter.
TEST_F(IkClientTest, BatchAnswerFieldsKeepOnlyTheirColumns) {
  const std::vector<std::string> batch = {
      "batch", "--upper", "104", "--lower",      "185", "--in",
      "-",     "--out",   "-",   "--chunk-size", "4"};
  const ProcessResult full = Ik(batch, CsvTargets(MixedTargets()));
  ASSERT_EQ(full.exit_code, 0) << full.stderr_text;
  const std::vector<std::string> full_lines = Lines(full.stdout_text);
  const std::vector<std::string> full_header = SplitCsv(full_lines[0]);
  const struct {
    std::string fields;
    std::vector<std::string> header;
  } cases[] = {
      {"angles,outcome",
       {"x", "y", "outcome", "shoulder_angle", "elbow_angle"}},
      {"outcome", {"x", "y", "outcome"}},
      {"end,miss_distance,end",
       {"x", "y", "outcome", "miss_distance", "end_x", "end_y"}},
      {"soften_distance", {"x", "y", "outcome"}},  // no --soften: no column
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.fields);
    std::vector<std::string> args = batch;
    args.insert(args.end(), {"--answer-fields", c.fields});
    const ProcessResult r = Ik(args, CsvTargets(MixedTargets()));
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const std::vector<std::string> lines = Lines(r.stdout_text);
    ASSERT_EQ(lines.size(), full_lines.size()) << r.stdout_text;
    EXPECT_EQ(SplitCsv(lines[0]), c.header);
    for (std::size_t i = 1; i < lines.size(); ++i) {
      const std::vector<std::string> row = SplitCsv(lines[i]);
      const std::vector<std::string> full_row = SplitCsv(full_lines[i]);
      ASSERT_EQ(row.size(), c.header.size()) << lines[i];
      for (std::size_t k = 0; k < row.size(); ++k) {
        const auto column =
            std::find(full_header.begin(), full_header.end(), c.header[k]);
        ASSERT_NE(column, full_header.end());
        EXPECT_EQ(row[k], full_row[column - full_header.begin()])
            << c.header[k] << " of " << lines[i];
      }
    }
  }

  // JSON Lines: the same keys.
  std::vector<std::string> args = batch;
  args.insert(args.end(), {"--format", "jsonl", "--answer-fields",
                           "miss_distance", "--soften", "0.1"});
  std::string input;
  for (const Point2& t : MixedTargets()) {
    input += nlohmann::json{{"x", t.x}, {"y", t.y}}.dump() + "\n";
  }
  const ProcessResult r = Ik(args, input);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const std::string& line : Lines(r.stdout_text)) {
    const auto row = nlohmann::ordered_json::parse(line);
    std::vector<std::string> keys;
    for (const auto& [key, value] : row.items()) keys.push_back(key);
    EXPECT_EQ(keys,
              (std::vector<std::string>{"x", "y", "outcome", "miss_distance"}))
        << line;
  }
}

TEST_F(IkClientTest, BatchReadsStdinAndWritesStdout) {
  const ProcessResult r = Ik({"batch", "--upper", "104", "--lower", "185",
                              "--in", "-", "--out", "-", "--chunk-size", "7"},
                             CsvTargets(MixedTargets()));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  ExpectCsvResults(r.stdout_text, MixedTargets());
}

TEST_F(IkClientTest, BatchOfManyTargetsUsesTheDefaultChunks) {
  // 25,000 targets: three SolveBatch calls of at most 10,000.
  std::vector<Point2> targets;
  for (int i = 0; i < 25000; ++i) {
    targets.push_back(LoadTarget(DefaultLoadLimb(), static_cast<unsigned>(i)));
  }
  const ProcessResult r = Ik(
      {"batch", "--upper", "104", "--lower", "185", "--in", "-", "--out", "-"},
      CsvTargets(targets));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::vector<std::string> lines = Lines(r.stdout_text);
  ASSERT_EQ(lines.size(), targets.size() + 1);
  for (const std::size_t i : {std::size_t{0}, std::size_t{9999},
                              std::size_t{10000}, std::size_t{24999}}) {
    const std::vector<std::string> f = SplitCsv(lines[i + 1]);
    ASSERT_EQ(f.size(), 8u);
    EXPECT_EQ(std::stod(f[0]), targets[i].x);
    ExpectMatchesDirectSolve(targets[i], f[2], std::stod(f[3]), std::stod(f[4]),
                             std::stod(f[5]), std::stod(f[6]), std::stod(f[7]));
  }
}

TEST_F(IkClientTest, BatchAnswerOverTheDefaultFourMegabytesFits) {
  // 120,000 targets in one call: the answer (~4.9 MB) is over gRPC's default
  // 4 MiB receive limit, which the client lifts.
  std::vector<Point2> targets;
  for (int i = 0; i < 120000; ++i) {
    targets.push_back(LoadTarget(DefaultLoadLimb(), static_cast<unsigned>(i)));
  }
  const ProcessResult r =
      Ik({"batch", "--upper", "104", "--lower", "185", "--in", "-", "--out",
          "-", "--chunk-size", "120000"},
         CsvTargets(targets));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::vector<std::string> lines = Lines(r.stdout_text);
  ASSERT_EQ(lines.size(), targets.size() + 1);
  const std::vector<std::string> last = SplitCsv(lines.back());
  ASSERT_EQ(last.size(), 8u);
  ExpectMatchesDirectSolve(targets.back(), last[2], std::stod(last[3]),
                           std::stod(last[4]), std::stod(last[5]),
                           std::stod(last[6]), std::stod(last[7]));
}

TEST_F(IkClientTest, MalformedBatchInputExitsTwoNamingTheLineAndSendsNothing) {
  // A refusing server address: had anything been sent, the exit would be 1.
  DeadPort dead;
  ASSERT_FALSE(dead.address().empty());
  struct Case {
    std::string format;
    std::string input;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"csv", "x,y\n1,2\n3,abc\n4,5\n", {"line 3", "'abc'"}},
      {"csv", "x,y\n1,2\n\n1,2,3\n", {"line 4", "'1,2,3'"}},
      {"csv", "x,y\n1,2\ninf,3\n", {"line 3", "'inf'"}},
      {"csv", "lat,lon\n1,2\n", {"line 1", "'lat,lon'"}},
      {"jsonl", "{\"x\":1,\"y\":2}\n{\"x\":1}\n", {"line 2", "\"y\""}},
      {"jsonl",
       "{\"x\":1,\"y\":2}\n{\"x\":\"a\",\"y\":2}\n",
       {"line 2", "'\"a\"'"}},
      {"jsonl", "{\"x\":1,\"y\":2}\n\n[1,2]\n", {"line 3", "'[1,2]'"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.input);
    const std::string out = TempPath("out");
    const ProcessResult r =
        IkAt({"batch", "--upper", "104", "--lower", "185", "--in", "-", "--out",
              out, "--format", c.format, "--server", dead.address()},
             c.input);
    EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
    EXPECT_EQ(r.stderr_text.rfind("ik: stdin: line ", 0), 0u) << r.stderr_text;
    for (const std::string& part : c.expected) {
      EXPECT_NE(r.stderr_text.find(part), std::string::npos) << r.stderr_text;
    }
    EXPECT_EQ(Lines(r.stderr_text).size(), 1u);
    EXPECT_FALSE(FileExists(out));  // The output is not even opened.
  }
}

TEST_F(IkClientTest, HealthServingExitsZero) {
  const ProcessResult r = Ik({"health"});
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "SERVING\n");
  const ProcessResult whole = Ik({"health", "--service", ""});
  EXPECT_EQ(whole.exit_code, 0) << whole.stderr_text;
  EXPECT_EQ(whole.stdout_text, "SERVING\n");
}

// 0.1.0's --timeout is a hidden alias of --timeout-seconds for one release:
// the container health checks of deployed manifests pass it.
TEST_F(IkClientTest, TimeoutWithoutSecondsIsAHiddenAlias) {
  const ProcessResult r = Ik({"health", "--timeout", "5"});
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "SERVING\n");
  // The value reaches the same check: the refusal names the new flag.
  const ProcessResult bad = Ik({"health", "--timeout", "0"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.stderr_text.find("--timeout-seconds"), std::string::npos)
      << bad.stderr_text;
  const ProcessResult help = IkAt({"health", "--help"});
  EXPECT_NE(help.stdout_text.find("--timeout-seconds"), std::string::npos);
  EXPECT_FALSE(
      std::regex_search(help.stdout_text, std::regex("--timeout(?!-seconds)")))
      << help.stdout_text;
}

TEST_F(IkClientTest, HealthOfAnUnknownServiceExitsThree) {
  const ProcessResult r = Ik({"health", "--service", "no.such.Service"});
  EXPECT_EQ(r.exit_code, 3) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "SERVICE_UNKNOWN\n");
  EXPECT_NE(r.stderr_text.find("no.such.Service"), std::string::npos);
}

TEST_F(IkClientTest, HealthAgainstADeadPortExitsOne) {
  DeadPort dead;
  ASSERT_FALSE(dead.address().empty());
  const ProcessResult r = IkAt({"health", "--server", dead.address()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.stdout_text, "");
  EXPECT_EQ(r.stderr_text.rfind("ik: Health.Check failed: UNAVAILABLE: ", 0),
            0u)
      << r.stderr_text;
}

TEST_F(IkClientTest, UsageErrorsExitTwoNamingTheFlagAndValue) {
  DeadPort dead;
  const std::vector<std::string> limb = {"--upper", "104", "--lower", "185"};
  auto with_limb = [&](std::vector<std::string> args) {
    args.insert(args.begin() + 1, limb.begin(), limb.end());
    return args;
  };
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {with_limb({"solve", "--target", "1,x"}), {"--target", "'1,x'"}},
      {with_limb({"solve", "--target", "1"}), {"--target", "'1'"}},
      {{"solve", "--upper", "nan", "--lower", "185", "--target", "1,1"},
       {"--upper", "'nan'"}},
      {{"solve", "--upper", "104", "--lower", "1e999", "--target", "1,1"},
       {"--lower", "'1e999'"}},
      {with_limb({"solve", "--target", "1,1", "--bend", "sideways"}),
       {"--bend", "'sideways'"}},
      {with_limb({"solve", "--target", "1,1", "--tolerance", "x"}),
       {"--tolerance", "'x'"}},
      {with_limb({"solve", "--target", "1,1", "--reference-direction", "1;0"}),
       {"--reference-direction", "'1;0'"}},
      {with_limb({"solve"}), {"--target"}},
      {with_limb({"solve", "--target", "1,1", "--frobnicate"}),
       {"--frobnicate"}},
      {with_limb({"solve", "--target", "1,1", "--timeout-seconds", "0"}),
       {"--timeout-seconds", "'0'"}},
      {with_limb({"batch", "--in", "-", "--out", "-", "--chunk-size", "0"}),
       {"--chunk-size", "'0'"}},
      {with_limb({"batch", "--in", "-", "--out", "-", "--format", "xml"}),
       {"--format", "'xml'"}},
      {with_limb({"batch", "--in", "/nonexistent/targets.csv", "--out", "-"}),
       {"--in", "/nonexistent/targets.csv"}},
      {with_limb({"batch", "--in", "-", "--out", "-", "--answer-fields",
                  "angles,angels"}),
       {"--answer-fields", "'angels'"}},
      {with_limb(
           {"batch", "--in", "-", "--out", "-", "--answer-fields", "elbow"}),
       {"--answer-fields", "'elbow'", "ik batch3"}},
      {{"load", "--rpc", "batch", "--answer-fields", ""},
       {"--answer-fields", "''"}},
      {{"load", "--answer-fields", "angles"},
       {"--answer-fields", "--rpc batch"}},
      {{"health", "--timeout-seconds", "-5"}, {"--timeout-seconds", "'-5'"}},
      {{"load", "--duration", "5parsecs"}, {"--duration", "'5parsecs'"}},
      {{"load", "--duration", "11m"}, {"--duration", "'11m'"}},
      {{"load", "--rpc", "unary"}, {"--rpc", "'unary'"}},
      {{"load", "--concurrency", "0"}, {"--concurrency", "'0'"}},
      {{"load", "--batch-size", "many"}, {"--batch-size", "'many'"}},
      {{"load", "--upper", "inf"}, {"--upper", "'inf'"}},
      {{"fly"}, {"fly"}},
      {{}, {"subcommand"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    if (!args.empty() && args[0] != "fly") {
      args.push_back("--server");
      args.push_back(dead.address());
    }
    std::string joined;
    for (const std::string& a : args) joined += a + " ";
    SCOPED_TRACE(joined);
    const ProcessResult r = IkAt(args);
    EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
    EXPECT_EQ(r.stdout_text, "");
    EXPECT_EQ(r.stderr_text.rfind("ik: ", 0), 0u) << r.stderr_text;
    EXPECT_EQ(Lines(r.stderr_text).size(), 1u) << r.stderr_text;
    for (const std::string& part : c.expected) {
      EXPECT_NE(r.stderr_text.find(part), std::string::npos) << r.stderr_text;
    }
  }
}

TEST_F(IkClientTest, HelpDocumentsCommandsFlagsAndExitCodes) {
  const ProcessResult top = IkAt({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  for (const char* part :
       {"solve", "batch", "health", "load", "--server", "--timeout-seconds",
        "Exit codes:", "  0  ", "  1  ", "  2  ", "  3  "}) {
    EXPECT_NE(top.stdout_text.find(part), std::string::npos) << part;
  }
  struct Case {
    std::string command;
    std::vector<std::string> flags;
  };
  for (const Case& c : std::vector<Case>{
           {"solve",
            {"--upper", "--lower", "--target", "--root", "--bend",
             "--tolerance", "--reference-direction", "--degrees", "--json",
             "--server", "--timeout-seconds", "Exit codes:"}},
           {"batch",
            {"--upper", "--lower", "--root", "--bend", "--tolerance", "--in",
             "--out", "--format", "--chunk-size", "10000",
             "x,y,outcome,shoulder_angle,elbow_angle,miss_distance,",
             "Exit codes:"}},
           {"health", {"--service", "ik.v1.IkService", "Exit codes:"}},
           {"load",
            {"--rpc", "--concurrency", "--duration", "--batch-size",
             "--max-calls", "--upper", "(default 104)", "(default 185)",
             "calls/s", "p99", "Exit codes:"}}}) {
    const ProcessResult r = IkAt({c.command, "--help"});
    EXPECT_EQ(r.exit_code, 0) << c.command;
    for (const std::string& flag : c.flags) {
      EXPECT_NE(r.stdout_text.find(flag), std::string::npos)
          << c.command << " " << flag;
    }
  }
}

// `ik load` for each rpc kind: a short bounded run with zero errors.
class IkLoadTest : public IkClientTest,
                   public ::testing::WithParamInterface<const char*> {};

TEST_P(IkLoadTest, ShortRunReportsThroughputAndNoErrors) {
  const ProcessResult r = Ik({"load", "--rpc", GetParam(), "--duration", "1s",
                              "--concurrency", "2", "--batch-size", "50"});
  EXPECT_EQ(r.exit_code, 0) << r.stdout_text << r.stderr_text;
  const std::string& out = r.stdout_text;
  EXPECT_NE(out.find(std::string("rpc:          ") + GetParam() + "\n"),
            std::string::npos)
      << out;
  const double calls = NumberAfter(out, "\ncalls:");
  EXPECT_GT(calls, 0) << out;
  EXPECT_GT(NumberAfter(out, "calls/s:"), 0) << out;
  const double targets = NumberAfter(out, "targets:");
  EXPECT_EQ(targets, std::string(GetParam()) == "batch" ? calls * 50 : calls);
  EXPECT_GT(NumberAfter(out, "targets/s:"), 0);
  const double elapsed = NumberAfter(out, "elapsed_s:");
  EXPECT_GE(elapsed, 1.0);
  EXPECT_LT(elapsed, 1.0 + 10.0);  // Duration plus at most one call timeout.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m,
      std::regex(
          R"(latency_us: +p50=(\d+) p90=(\d+) p99=(\d+) p99.9=(\d+) max=(\d+))")))
      << out;
  EXPECT_LE(std::stol(m[1]), std::stol(m[2]));
  EXPECT_LE(std::stol(m[2]), std::stol(m[3]));
  EXPECT_LE(std::stol(m[3]), std::stol(m[4]));
  EXPECT_LE(std::stol(m[4]), std::stol(m[5]));
  EXPECT_GT(std::stol(m[5]), 0);
  EXPECT_NE(out.find("errors:       0\n"), std::string::npos) << out;
}

TEST_P(IkLoadTest, MaxCallsStopsBeforeTheDuration) {
  const ProcessResult r = Ik({"load", "--rpc", GetParam(), "--duration", "10m",
                              "--max-calls", "120", "--concurrency", "3"});
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 0) << r.stdout_text << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("\ncalls:        120 (ok 120)\n"),
            std::string::npos)
      << r.stdout_text;
  EXPECT_LT(NumberAfter(r.stdout_text, "elapsed_s:"), 60.0);
}

INSTANTIATE_TEST_SUITE_P(EachRpc, IkLoadTest,
                         ::testing::Values("solve", "batch", "stream"));

TEST_F(IkClientTest, LoadCountsErrorsByCodeAndExitsOne) {
  DeadPort dead;
  const ProcessResult r = IkAt({"load", "--duration", "300ms", "--server",
                                dead.address(), "--timeout-seconds", "2"});
  EXPECT_EQ(r.exit_code, 1) << r.stderr_text;
  EXPECT_TRUE(std::regex_search(
      r.stdout_text,
      std::regex(R"(errors: +[1-9]\d* \(UNAVAILABLE=[1-9]\d*\))")))
      << r.stdout_text;
  EXPECT_NE(r.stderr_text.find("errors (see the errors line)"),
            std::string::npos);

  const ProcessResult invalid =
      Ik({"load", "--rpc", "stream", "--upper", "-1", "--max-calls", "5"});
  EXPECT_EQ(invalid.exit_code, 1);
  EXPECT_NE(invalid.stdout_text.find("(INVALID_ARGUMENT=5)"), std::string::npos)
      << invalid.stdout_text;
}

}  // namespace
}  // namespace ik::client
