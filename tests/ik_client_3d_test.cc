// `ik solve3` and `ik batch3` as a user runs them: the real `ik` binary
// against a live ikd, answers checked against direct Solve3 calls; plus the
// 3D parsing and formatting of ik::client.
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/batch_io.h"
#include "client/format.h"
#include "client/options.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "tests/client_fixture.h"

namespace ik::client {
namespace {

using ik::testing::IkClientFixture;
using ik::testing::Lines;
using ik::testing::ProcessResult;
using ik::testing::SplitCsv;

// ---------------------------------------------------------------------------
// Library checks.

TEST(IkClient3dOptionsTest, ParsesVec3AndRejectsJunk) {
  const auto ok = ParseVec3("--pole", " 1 , -2.5e1 ,3");
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(ok.value().x, 1.0);
  EXPECT_EQ(ok.value().y, -25.0);
  EXPECT_EQ(ok.value().z, 3.0);
  for (const char* bad : {"1,2", "1,2,3,4", "1,x,3", "nan,0,0", "0,0,inf", ",,",
                          "", "1e999,0,0"}) {
    const auto result = ParseVec3("--pole", bad);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument)
        << bad;
    EXPECT_EQ(result.status().message(),
              std::string("--pole: expected x,y,z (three finite numbers), "
                          "got '") +
                  bad + "'");
  }
}

TEST(IkClient3dBatchIoTest, ErrorsNameTheLineAndTheValue) {
  struct Case {
    const char* input;
    BatchFormat format;
    const char* expected;
  };
  for (const Case& c : std::vector<Case>{
           {"x,y,z\n1,2,3\n3,abc,1\n", BatchFormat::kCsv,
            "line 3: bad y value 'abc' (expected a finite number)"},
           {"x,y,z\n1,2\n", BatchFormat::kCsv,
            "line 2: expected three values x,y,z, got '1,2'"},
           {"x,y\n1,2\n", BatchFormat::kCsv,
            "line 1: expected the header row x,y,z, got 'x,y'"},
           {"", BatchFormat::kCsv,
            "line 1: expected the header row x,y,z, got end of input"},
           {"{\"x\":1,\"y\":2}\n", BatchFormat::kJsonl,
            "line 1: missing \"z\" in '{\"x\":1,\"y\":2}'"},
           {"\n{\"x\":1,\"y\":2,\"z\":\"a\"}\n", BatchFormat::kJsonl,
            "line 2: bad z value '\"a\"' (expected a finite number)"},
           {"[1,2,3]\n", BatchFormat::kJsonl,
            "line 1: expected a JSON object"}}) {
    std::istringstream in(c.input);
    const auto result = ReadTargets3(in, c.format);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument)
        << c.input;
    EXPECT_NE(result.status().message().find(c.expected), std::string::npos)
        << result.status().message();
  }
  std::istringstream good("x,y,z\r\n1,2,3\n\n -3.5 , 4e1 ,0\n");
  const auto result = ReadTargets3(good, BatchFormat::kCsv);
  ASSERT_TRUE(result.ok()) << result.status().message();
  ASSERT_EQ(result.value().size(), 2u);
  EXPECT_EQ(result.value()[1].x, -3.5);
  EXPECT_EQ(result.value()[1].y, 40.0);
  EXPECT_EQ(result.value()[1].z, 0.0);
}

// ---------------------------------------------------------------------------
// The binary against a live ikd.

constexpr double kUpper = 104.0;
constexpr double kLower = 185.0;

class IkClient3dTest : public IkClientFixture {
 protected:
  using IkClientFixture::DirectSolve3;

  // A direct Solve3 for the classic limb, the reference for the client.
  ik::v1::Solve3Response DirectSolve3(Vec3 target, Vec3 pole, Vec3 root = {}) {
    ik::v1::Solve3Request request;
    request.mutable_limb()->mutable_root()->set_x(root.x);
    request.mutable_limb()->mutable_root()->set_y(root.y);
    request.mutable_limb()->mutable_root()->set_z(root.z);
    request.mutable_limb()->set_upper_length(kUpper);
    request.mutable_limb()->set_lower_length(kLower);
    request.mutable_target()->set_x(target.x);
    request.mutable_target()->set_y(target.y);
    request.mutable_target()->set_z(target.z);
    request.mutable_pole()->set_x(pole.x);
    request.mutable_pole()->set_y(pole.y);
    request.mutable_pole()->set_z(pole.z);
    return DirectSolve3(request);
  }
};

TEST_F(IkClient3dTest, Solve3TextShowsTheClassicTriangle) {
  const ProcessResult r =
      Ik({"solve3", "--upper", "104", "--lower", "185", "--root", "0,0,0",
          "--target", "0,0,225", "--pole", "0,100,0"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stderr_text, "");
  const ik::v1::Solve3Response direct = DirectSolve3({0, 0, 225}, {0, 100, 0});
  const std::string expected =
      "outcome:          REACHED\n"
      "elbow:            (" +
      FormatNumber(direct.elbow().x()) + ", " +
      FormatNumber(direct.elbow().y()) + ", " +
      FormatNumber(direct.elbow().z()) +
      ")\n"
      "end:              (" +
      FormatNumber(direct.end().x()) + ", " + FormatNumber(direct.end().y()) +
      ", " + FormatNumber(direct.end().z()) +
      ")\n"
      "elbow_angle:      " +
      FormatNumber(direct.elbow_angle()) +
      " rad\n"
      "bend_normal:      (-1, 0, 0)\n"
      "miss_distance:    " +
      FormatNumber(direct.miss_distance()) +
      "\n"
      "stretch_factor:   1\n"
      "soften_distance:  0\n";
  EXPECT_EQ(r.stdout_text, expected);
  // 180 - 98.3439 deg interior: the bend of the classic triangle.
  EXPECT_NEAR(direct.elbow_angle() * 180 / std::acos(-1), 81.656099, 1e-5);
  EXPECT_GT(direct.elbow().y(), 0);  // toward the pole
}

TEST_F(IkClient3dTest, Solve3JsonWithStretchAndSoften) {
  ProcessResult r =
      Ik({"solve3", "--upper", "104", "--lower", "185", "--target", "0,400,0",
          "--pole", "0,0,50", "--stretch", "1.5", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  nlohmann::json json = nlohmann::json::parse(r.stdout_text);
  EXPECT_EQ(json["outcome"], "REACHED_SINGULAR");
  EXPECT_DOUBLE_EQ(json["stretchFactor"].get<double>(), 400.0 / 289);
  EXPECT_EQ(json["elbowAngle"].get<double>(), 0.0);
  EXPECT_EQ(json["softenDistance"].get<double>(), 0.0);

  r = Ik({"solve3", "--upper", "104", "--lower", "185", "--target", "0,289,0",
          "--pole", "0,0,50", "--soften", "0.2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  json = nlohmann::json::parse(r.stdout_text);
  EXPECT_EQ(json["outcome"], "REACHED");
  EXPECT_GT(json["softenDistance"].get<double>(), 0.0);
  EXPECT_NEAR(json["missDistance"].get<double>(),
              json["softenDistance"].get<double>(), 1e-9);
}

// The classic triangle bends by 1.42517 rad; elbow limits below that keep the
// bend at the nearest limit (LIMITED), for solve3 and batch3 alike.
TEST_F(IkClient3dTest, ElbowLimitsReachTheServer) {
  ProcessResult r =
      Ik({"solve3", "--upper", "104", "--lower", "185", "--target", "0,0,225",
          "--pole", "0,100,0", "--elbow-limits", "0,1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  nlohmann::json json = nlohmann::json::parse(r.stdout_text);
  EXPECT_EQ(json["outcome"], "LIMITED");
  EXPECT_NEAR(json["elbowAngle"].get<double>(), 1.0, 1e-12);
  EXPECT_GT(json["missDistance"].get<double>(), 1.0);

  r = Ik({"solve3", "--upper", "104", "--lower", "185", "--target", "0,0,225",
          "--pole", "0,100,0", "--elbow-limits", "0,3", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  json = nlohmann::json::parse(r.stdout_text);
  EXPECT_EQ(json["outcome"], "REACHED");

  r = Ik({"batch3", "--upper", "104", "--lower", "185", "--pole", "0,100,0",
          "--elbow-limits", "0,1", "--in", "-", "--out", "-", "--answer-fields",
          "angles"},
         "x,y,z\n0,0,225\n0,0,289\n");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::vector<std::string> lines = Lines(r.stdout_text);
  ASSERT_EQ(lines.size(), 3u) << r.stdout_text;
  EXPECT_EQ(lines[0], "x,y,z,outcome,elbow_angle");
  EXPECT_EQ(SplitCsv(lines[1])[3], "LIMITED");
  EXPECT_NEAR(std::stod(SplitCsv(lines[1])[4]), 1.0, 1e-12);
  EXPECT_EQ(SplitCsv(lines[2])[3], "REACHED_SINGULAR");  // straight: in range

  r = Ik({"solve3", "--upper", "104", "--lower", "185", "--target", "0,0,225",
          "--pole", "0,100,0", "--elbow-limits", "2,1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.stderr_text.rfind(
                "ik: Solve3 failed: INVALID_ARGUMENT: elbow_limits.", 0),
            0u)
      << r.stderr_text;
}

TEST_F(IkClient3dTest, ServerValidationErrorExitsOneWithTheServersMessage) {
  struct Case {
    std::vector<std::string> extra;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{
           {{"--upper", "-1", "--lower", "185"},
            "ik: Solve3 failed: INVALID_ARGUMENT: limb.upper_length must be "
            "finite and > 0 (at most 1e+300), got -1\n"},
           {{"--upper", "104", "--lower", "185", "--stretch", "0.5"},
            "ik: Solve3 failed: INVALID_ARGUMENT: stretch.max_ratio must be "
            "finite and >= 1, got 0.5\n"},
           {{"--upper", "104", "--lower", "185", "--soften", "1.5"},
            "ik: Solve3 failed: INVALID_ARGUMENT: soften must be in [0, 1], "
            "got 1.5\n"}}) {
    std::vector<std::string> args = {"solve3", "--target", "1,2,3", "--pole",
                                     "0,0,1"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const ProcessResult r = Ik(args);
    EXPECT_EQ(r.exit_code, 1) << r.stderr_text;
    EXPECT_EQ(r.stdout_text, "");
    EXPECT_EQ(r.stderr_text, c.message);
  }
}

TEST_F(IkClient3dTest, UsageErrorsExitTwoNamingTheFlag) {
  const std::vector<std::string> base = {"--upper", "104", "--lower", "185"};
  struct Case {
    std::vector<std::string> args;
    std::string message;  // a prefix of stderr
  };
  for (const Case& c : std::vector<Case>{
           {{"solve3", "--target", "1,2", "--pole", "0,0,1"},
            "ik: --target: expected x,y,z (three finite numbers), got '1,2'"},
           {{"solve3", "--target", "1,2,3", "--pole", "0,nan,1"},
            "ik: --pole: expected x,y,z (three finite numbers), got "
            "'0,nan,1'"},
           {{"solve3", "--target", "1,2,3", "--pole", "0,0,1", "--root", "1,2"},
            "ik: --root: expected x,y,z"},
           {{"solve3", "--target", "1,2,3", "--pole", "0,0,1", "--stretch",
             "big"},
            "ik: --stretch: expected a finite number, got 'big'"},
           {{"solve3", "--target", "1,2,3", "--pole", "0,0,1", "--soften", "x"},
            "ik: --soften: expected a finite number, got 'x'"},
           {{"solve3", "--target", "1,2,3"}, "ik: --pole is required"},
           {{"batch3", "--in", "-", "--out", "-"},
            "ik: --pole: required by ik batch3"},
           {{"batch", "--in", "-", "--out", "-", "--pole", "0,0,1"},
            "ik: --pole: only for a spatial limb"},
           {{"batch3", "--in", "-", "--out", "-", "--pole", "0,0,1", "--bend",
             "negative"},
            "ik: --bend: not used by ik batch3"},
           {{"batch3", "--in", "-", "--out", "-", "--pole", "0,0,1", "--root",
             "0,0"},
            "ik: --root: expected x,y,z"},
           {{"batch3", "--in", "-", "--out", "-", "--pole", "0,0,1", "--limits",
             "0,1,0,1"},
            "ik: --limits: planar limbs only (ik batch), not ik batch3"},
           {{"batch3", "--in", "-", "--out", "-", "--pole", "0,0,1",
             "--stretch", "big"},
            "ik: --stretch: expected a finite number, got 'big'"},
           {{"solve3", "--target", "1,2,3", "--pole", "0,0,1", "--limits",
             "0,1,0,1"},
            "ik: --limits: planar limbs only (ik batch), not ik solve3; "
            "--elbow-limits MIN,MAX bounds the spatial bend"},
           {{"solve3", "--target", "1,2,3", "--pole", "0,0,1", "--elbow-limits",
             "1"},
            "ik: --elbow-limits: expected MIN,MAX (two finite numbers, "
            "radians), got '1'"},
           {{"batch3", "--in", "-", "--out", "-", "--pole", "0,0,1",
             "--elbow-limits", "0,x"},
            "ik: --elbow-limits: expected MIN,MAX (two finite numbers, "
            "radians), got '0,x'"},
           {{"batch", "--in", "-", "--out", "-", "--elbow-limits", "0,1"},
            "ik: The following arguments were not expected: 0,1 "
            "--elbow-limits"}}) {
    std::vector<std::string> args = c.args;
    args.insert(args.begin() + 1, base.begin(), base.end());
    const ProcessResult r = Ik(args, "x,y,z\n1,2,3\n");
    EXPECT_EQ(r.exit_code, 2) << c.message << "\n" << r.stderr_text;
    EXPECT_EQ(r.stdout_text, "");
    EXPECT_EQ(r.stderr_text.rfind(c.message, 0), 0u) << r.stderr_text;
  }
}

TEST_F(IkClient3dTest, BatchCsvMatchesDirectSolves) {
  const std::vector<Vec3> targets = {
      {0, 0, 225},    {300, 0, 0}, {0, 0, 0}, {10, 10, 10},
      {-50, 120, 80}, {0, 100, 0}};  // the last: on the pole's line
  std::string csv = "x,y,z\n";
  for (const Vec3& t : targets) {
    csv += FormatNumber(t.x) + "," + FormatNumber(t.y) + "," +
           FormatNumber(t.z) + "\n";
  }
  const std::string in = TempPath("in.csv"), out = TempPath("out.csv");
  std::ofstream(in) << csv;
  const ProcessResult r =
      Ik({"batch3", "--upper", "104", "--lower", "185", "--root", "1,2,3",
          "--pole", "0,100,0", "--in", in, "--out", out, "--chunk-size", "4"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  std::stringstream text;
  text << std::ifstream(out).rdbuf();
  const std::vector<std::string> lines = Lines(text.str());
  ASSERT_EQ(lines.size(), targets.size() + 1) << text.str();
  EXPECT_EQ(lines[0],
            "x,y,z,outcome,elbow_x,elbow_y,elbow_z,end_x,end_y,end_z,"
            "elbow_angle,miss_distance");
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const std::vector<std::string> f = SplitCsv(lines[i + 1]);
    ASSERT_EQ(f.size(), 12u) << lines[i + 1];
    const ik::v1::Solve3Response d =
        DirectSolve3(targets[i], {0, 100, 0}, {1, 2, 3});
    EXPECT_EQ(std::stod(f[0]), targets[i].x);
    EXPECT_EQ(std::stod(f[2]), targets[i].z);
    EXPECT_EQ(f[3], ik::v1::Outcome_Name(d.outcome()));
    EXPECT_EQ(std::stod(f[4]), d.elbow().x());
    EXPECT_EQ(std::stod(f[5]), d.elbow().y());
    EXPECT_EQ(std::stod(f[6]), d.elbow().z());
    EXPECT_EQ(std::stod(f[7]), d.end().x());
    EXPECT_EQ(std::stod(f[8]), d.end().y());
    EXPECT_EQ(std::stod(f[9]), d.end().z());
    EXPECT_EQ(std::stod(f[10]), d.elbow_angle());
    EXPECT_EQ(std::stod(f[11]), d.miss_distance());
  }
  std::remove(in.c_str());
  std::remove(out.c_str());
}

// 0.1.0's `ik batch --3d` still runs the spatial batch for one release,
// answering as ik batch3 does, but --help no longer lists it.
TEST_F(IkClient3dTest, BatchWith3dIsAHiddenAliasOfBatch3) {
  const std::vector<std::string> limb = {"--upper", "104",     "--lower", "185",
                                         "--pole",  "0,100,0", "--in",    "-",
                                         "--out",   "-"};
  std::vector<std::string> alias = {"batch", "--3d"};
  alias.insert(alias.end(), limb.begin(), limb.end());
  std::vector<std::string> batch3 = {"batch3"};
  batch3.insert(batch3.end(), limb.begin(), limb.end());
  const std::string csv = "x,y,z\n0,0,225\n10,10,10\n";
  const ProcessResult old_spelling = Ik(alias, csv);
  const ProcessResult new_spelling = Ik(batch3, csv);
  ASSERT_EQ(old_spelling.exit_code, 0) << old_spelling.stderr_text;
  ASSERT_EQ(new_spelling.exit_code, 0) << new_spelling.stderr_text;
  EXPECT_EQ(old_spelling.stdout_text, new_spelling.stdout_text);
  EXPECT_EQ(Lines(old_spelling.stdout_text).size(), 3u);

  const ProcessResult help = IkAt({"batch", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_EQ(help.stdout_text.find("--3d"), std::string::npos);
  EXPECT_EQ(help.stdout_text.find("--pole"), std::string::npos);
  const ProcessResult top = IkAt({"--help"});
  EXPECT_NE(top.stdout_text.find("batch3"), std::string::npos);
}

// --stretch and --soften reach the server and add their columns (CSV) or
// keys (JSONL); stretch_factor and soften_distance match direct Solve3 calls.
TEST_F(IkClient3dTest, BatchStretchAndSoftenAddTheirColumns) {
  ProcessResult r =
      Ik({"batch3", "--upper", "104", "--lower", "185", "--pole", "0,100,0",
          "--stretch", "1.5", "--in", "-", "--out", "-"},
         "x,y,z\n400,0,0\n0,0,225\n");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  std::vector<std::string> lines = Lines(r.stdout_text);
  ASSERT_EQ(lines.size(), 3u) << r.stdout_text;
  EXPECT_EQ(lines[0],
            "x,y,z,outcome,elbow_x,elbow_y,elbow_z,end_x,end_y,end_z,"
            "elbow_angle,miss_distance,stretch_factor");
  std::vector<std::string> f = SplitCsv(lines[1]);
  ASSERT_EQ(f.size(), 13u) << lines[1];
  EXPECT_EQ(f[3], "REACHED_SINGULAR");
  EXPECT_EQ(std::stod(f[12]), 400.0 / (kUpper + kLower));
  EXPECT_EQ(std::stod(SplitCsv(lines[2])[12]), 1.0);

  r = Ik({"batch3", "--format", "jsonl", "--upper", "104", "--lower", "185",
          "--pole", "0,100,0", "--soften", "0.2", "--in", "-", "--out", "-"},
         "{\"x\": 280, \"y\": 0, \"z\": 0}\n");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  lines = Lines(r.stdout_text);
  ASSERT_EQ(lines.size(), 1u) << r.stdout_text;
  const nlohmann::json row = nlohmann::json::parse(lines[0]);
  EXPECT_FALSE(row.contains("stretch_factor"));
  ASSERT_TRUE(row.contains("soften_distance")) << lines[0];
  EXPECT_GT(row["soften_distance"].get<double>(), 0.0);
  EXPECT_EQ(row["soften_distance"].get<double>(),
            row["miss_distance"].get<double>());
}

// --answer-fields in ik batch3: elbow is allowed, the columns follow the full
// output's order, with its values.
TEST_F(IkClient3dTest, BatchAnswerFieldsKeepOnlyTheirColumns) {
  const std::vector<std::string> batch = {
      "batch3",    "--upper", "104",  "--lower", "185",   "--pole", "0,100,0",
      "--stretch", "1.5",     "--in", "-",       "--out", "-"};
  const std::string input = "x,y,z\n400,0,0\n0,0,225\n10,20,30\n";
  const ProcessResult full = Ik(batch, input);
  ASSERT_EQ(full.exit_code, 0) << full.stderr_text;
  std::vector<std::string> args = batch;
  args.insert(args.end(), {"--answer-fields", "stretch_factor,elbow"});
  const ProcessResult r = Ik(args, input);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::vector<std::string> lines = Lines(r.stdout_text);
  const std::vector<std::string> full_lines = Lines(full.stdout_text);
  ASSERT_EQ(lines.size(), 4u) << r.stdout_text;
  EXPECT_EQ(lines[0], "x,y,z,outcome,elbow_x,elbow_y,elbow_z,stretch_factor");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = SplitCsv(lines[i]);
    const std::vector<std::string> all = SplitCsv(full_lines[i]);
    ASSERT_EQ(f.size(), 8u) << lines[i];
    ASSERT_EQ(all.size(), 13u) << full_lines[i];
    EXPECT_EQ(std::vector<std::string>(f.begin(), f.begin() + 7),
              std::vector<std::string>(all.begin(), all.begin() + 7));
    EXPECT_EQ(f[7], all[12]);
  }
}

TEST_F(IkClient3dTest, BatchJsonlOnStdinMatchesDirectSolves) {
  const ProcessResult r =
      Ik({"batch3", "--format", "jsonl", "--upper", "104", "--lower", "185",
          "--pole", "0,0,-40", "--in", "-", "--out", "-"},
         "{\"x\": 150, \"y\": 160, \"z\": 0, \"tag\": \"a\"}\n\n"
         "{\"x\": 0, \"y\": 0, \"z\": 0}\n");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const std::vector<std::string> lines = Lines(r.stdout_text);
  ASSERT_EQ(lines.size(), 2u) << r.stdout_text;
  const Vec3 targets[] = {{150, 160, 0}, {0, 0, 0}};
  for (std::size_t i = 0; i < 2; ++i) {
    const nlohmann::json row = nlohmann::json::parse(lines[i]);
    const ik::v1::Solve3Response d = DirectSolve3(targets[i], {0, 0, -40});
    EXPECT_EQ(row["outcome"], ik::v1::Outcome_Name(d.outcome()));
    EXPECT_EQ(row["elbow_z"].get<double>(), d.elbow().z());
    EXPECT_EQ(row["end_y"].get<double>(), d.end().y());
    EXPECT_EQ(row["elbow_angle"].get<double>(), d.elbow_angle());
    EXPECT_EQ(row["miss_distance"].get<double>(), d.miss_distance());
  }
}

TEST_F(IkClient3dTest, MalformedBatchInputExitsTwoAndServerErrorExitsOne) {
  ProcessResult r = Ik({"batch3", "--upper", "104", "--lower", "185", "--pole",
                        "0,0,1", "--in", "-", "--out", "-"},
                       "x,y,z\n1,2,3\n4,5\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.stdout_text, "");  // nothing sent, nothing written
  EXPECT_EQ(r.stderr_text,
            "ik: stdin: line 3: expected three values x,y,z, got '4,5'\n");
  r = Ik({"batch3", "--upper", "0", "--lower", "185", "--pole", "0,0,1", "--in",
          "-", "--out", "-"},
         "x,y,z\n1,2,3\n");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.stderr_text,
            "ik: Solve3Batch failed: INVALID_ARGUMENT: limb.upper_length must "
            "be finite and > 0 (at most 1e+300), got 0\n");
}

}  // namespace
}  // namespace ik::client
