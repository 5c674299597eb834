// `ik joints` as a user runs it: the real `ik` binary against a live ikd,
// JSON lines in and out; plus the reading and printing of ik::client.
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/joints.h"
#include "google/protobuf/util/json_util.h"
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
using ik::testing::ReadFile;

// The classic limb along +x with identity joint frames: root at the origin,
// elbow at 104, end at 289, the hinge +z (unset); `target` and `pole` as
// given. One JSON line.
std::string ChainLine(const std::string& target, const std::string& pole,
                      const std::string& extra = "") {
  const std::string axes = R"("xAxis":{"x":1},"yAxis":{"y":1},"zAxis":{"z":1})";
  return R"({"rootJoint":{)" + axes + R"(},"elbowJoint":{)" + axes +
         R"(,"origin":{"x":104}},"endJoint":{)" + axes +
         R"(,"origin":{"x":289}},"target":)" + target + R"(,"pole":)" + pole +
         extra + "}";
}

// ---------------------------------------------------------------------------
// Library checks.

TEST(JointsInputTest, ReadsEveryLineAndSkipsBlankOnes) {
  std::istringstream in(
      ChainLine(R"({"x":225})", R"({"y":100})") + "\n\n \t\r\n" +
      ChainLine(R"({"x":1,"y":2,"z":3})", R"({"z":9})") + "\n");
  const auto chains = ReadJointsRequests(in);
  ASSERT_TRUE(chains.ok()) << chains.status().message();
  ASSERT_EQ(chains->size(), 2u);
  EXPECT_EQ((*chains)[0].line, 1);
  EXPECT_EQ((*chains)[0].request.target().x(), 225.0);
  EXPECT_EQ((*chains)[0].request.elbow_joint().origin().x(), 104.0);
  EXPECT_EQ((*chains)[1].line, 4);
  EXPECT_EQ((*chains)[1].request.target().z(), 3.0);
  EXPECT_EQ((*chains)[1].request.pole().z(), 9.0);
  // The proto's own field names read too.
  std::istringstream snake(
      R"({"root_joint":{"x_axis":{"x":2}},"twist_angle":0.5})");
  const auto snake_chains = ReadJointsRequests(snake);
  ASSERT_TRUE(snake_chains.ok()) << snake_chains.status().message();
  EXPECT_EQ((*snake_chains)[0].request.root_joint().x_axis().x(), 2.0);
  EXPECT_EQ((*snake_chains)[0].request.twist_angle(), 0.5);
}

TEST(JointsInputTest, ErrorsNameTheLine) {
  for (const auto& [input, expected] :
       std::vector<std::pair<std::string, std::string>>{
           {"{\"target\": {\"x\": 1}}\n{\"targte\": {}}\n",
            "line 2: not a JSON ik.v1.SolveJointsRequest: "},
           {"\n\n[1, 2]\n", "line 3: not a JSON ik.v1.SolveJointsRequest: "},
           {"{\"weight\": \"heavy\"}\n",
            "line 1: not a JSON ik.v1.SolveJointsRequest: "},
           {"{\"target\": {\"x\": 1}\n",
            "line 1: not a JSON ik.v1.SolveJointsRequest: "}}) {
    std::istringstream in(input);
    const auto result = ReadJointsRequests(in);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument)
        << input;
    EXPECT_EQ(result.status().message().rfind(expected, 0), 0u)
        << result.status().message();
    EXPECT_EQ(result.status().message().find('\n'), std::string::npos);
  }
}

TEST(JointsOutputTest, OneLineWithEveryFieldZerosIncluded) {
  ik::v1::SolveJointsResponse answer;
  answer.set_outcome(ik::v1::TOO_FAR);
  answer.mutable_root_correction()->set_w(1.0);
  answer.set_miss_distance(0.25);
  const std::string line = FormatJointsAnswer(answer);
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);
  const nlohmann::json json = nlohmann::json::parse(line);
  EXPECT_EQ(json["outcome"], "TOO_FAR");
  EXPECT_EQ(json["missDistance"].get<double>(), 0.25);
  EXPECT_EQ(json["rootCorrection"]["w"].get<double>(), 1.0);
  EXPECT_EQ(json["rootCorrection"]["x"].get<double>(), 0.0);
  EXPECT_EQ(json["elbowAngle"].get<double>(), 0.0);
  EXPECT_EQ(json["softenDistance"].get<double>(), 0.0);
}

// ---------------------------------------------------------------------------
// The binary against a live ikd.

class IkClientJointsTest : public IkClientFixture {
 protected:
  // The chains of `lines` (one JSON request each) as one direct
  // SolveJointsBatch call, printed as ik joints prints them: the reference.
  std::string DirectAnswers(const std::vector<std::string>& lines) const {
    ik::v1::SolveJointsBatchRequest request;
    for (const std::string& line : lines) {
      EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(
                      line, request.add_chains())
                      .ok())
          << line;
    }
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::seconds(10));
    ik::v1::SolveJointsBatchResponse response;
    const grpc::Status status =
        stub_->SolveJointsBatch(&context, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    std::string text;
    for (const auto& chain : response.chains()) {
      text += FormatJointsAnswer(chain);
    }
    return text;
  }
};

// The classic triangle (sides 104, 185, 225) posed in the z = 0 plane: by
// the law of cosines the root turns by A = acos(27216 / 46800) = 54.4412 deg
// about +z toward the pole, and the interior angle at the elbow is
// acos((104^2 + 185^2 - 225^2) / (2 * 104 * 185)) = 98.3439 deg, so the
// lower bone turns by -(180 - 98.3439) deg about the hinge.
TEST_F(IkClientJointsTest, TheClassicTriangleAsJointCorrections) {
  const ProcessResult r = Ik({"joints", "--in", "-"},
                             ChainLine(R"({"x":225})", R"({"y":100})") + "\n");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stderr_text, "");
  const std::vector<std::string> lines = Lines(r.stdout_text);
  ASSERT_EQ(lines.size(), 1u) << r.stdout_text;
  const nlohmann::json json = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(json["outcome"], "REACHED");
  const double root_turn = std::acos(27216.0 / 46800.0);
  const double interior =
      std::acos((104.0 * 104 + 185.0 * 185 - 225.0 * 225) / (2 * 104.0 * 185));
  EXPECT_NEAR(root_turn * 180 / std::numbers::pi, 54.4412, 1e-4);
  EXPECT_NEAR(interior * 180 / std::numbers::pi, 98.3439, 1e-4);
  const double elbow_turn = -(std::numbers::pi - interior);
  const auto expect_quat = [](const nlohmann::json& q, double z, double w) {
    EXPECT_NEAR(q["x"].get<double>(), 0.0, 1e-12) << q;
    EXPECT_NEAR(q["y"].get<double>(), 0.0, 1e-12) << q;
    EXPECT_NEAR(q["z"].get<double>(), z, 1e-12) << q;
    EXPECT_NEAR(q["w"].get<double>(), w, 1e-12) << q;
  };
  expect_quat(json["rootCorrection"], std::sin(root_turn / 2),
              std::cos(root_turn / 2));
  expect_quat(json["elbowCorrection"], std::sin(elbow_turn / 2),
              std::cos(elbow_turn / 2));
  expect_quat(json["endCorrection"], 0.0, 1.0);
  EXPECT_NEAR(json["elbow"]["x"].get<double>(), 104 * std::cos(root_turn),
              1e-9);
  EXPECT_NEAR(json["elbow"]["y"].get<double>(), 104 * std::sin(root_turn),
              1e-9);
  EXPECT_NEAR(json["end"]["x"].get<double>(), 225.0, 1e-9);
  EXPECT_NEAR(json["end"]["y"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(json["elbowAngle"].get<double>(), std::numbers::pi - interior,
              1e-12);
  EXPECT_LT(json["missDistance"].get<double>(), 1e-9);
  // The corrected end frame sits on the target.
  EXPECT_NEAR(json["endJoint"]["origin"]["x"].get<double>(), 225.0, 1e-9);
}

TEST_F(IkClientJointsTest, EveryChunkSizeGivesTheDirectAnswersInOrder) {
  const std::vector<std::string> chains = {
      ChainLine(R"({"x":225})", R"({"y":100})"),
      ChainLine(R"({"x":500})", R"({"y":100})"),
      ChainLine(R"({"x":20,"y":30,"z":40})", R"({"z":-50})"),
      ChainLine(R"({"x":100,"y":100})", R"({"y":-10})",
                R"(,"weight":0.5,"twistAngle":0.3)")};
  std::string input;
  for (const std::string& chain : chains) input += chain + "\n\n";
  const std::string expected = DirectAnswers(chains);
  ASSERT_EQ(Lines(expected).size(), chains.size());
  for (const char* chunk : {"1", "3", "1000"}) {
    const ProcessResult r =
        Ik({"joints", "--in", "-", "--chunk-size", chunk}, input);
    ASSERT_EQ(r.exit_code, 0) << chunk << ": " << r.stderr_text;
    EXPECT_EQ(r.stdout_text, expected) << chunk;
  }
  // From a file into a file.
  const std::string in_path = TempPath("chains.jsonl");
  const std::string out_path = TempPath("answers.jsonl");
  {
    std::ofstream file(in_path);
    file << input;
  }
  const ProcessResult r = Ik({"joints", "--in", in_path, "--out", out_path});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "");
  EXPECT_EQ(ReadFile(out_path), expected);
}

TEST_F(IkClientJointsTest, EmptyInputAnswersNothing) {
  const ProcessResult r = Ik({"joints", "--in", "-"}, "\n \n");
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "");
  EXPECT_EQ(r.stderr_text, "");
}

// A chain the server refuses fails the call with the server's message and the
// line its chains[0] came from; the chunks before it stay written.
TEST_F(IkClientJointsTest, ARefusedChainExitsOneNamingTheFieldAndTheLine) {
  const std::string good = ChainLine(R"({"x":225})", R"({"y":100})");
  const std::string bad =
      ChainLine(R"({"x":225})", R"({"y":100})", R"(,"weight":2)");
  const std::string input = good + "\n\n" + bad + "\n";
  ProcessResult r = Ik({"joints", "--in", "-", "--chunk-size", "1"}, input);
  EXPECT_EQ(r.exit_code, 1) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, DirectAnswers({good}));
  EXPECT_EQ(r.stderr_text.rfind("ik: SolveJointsBatch failed: "
                                "INVALID_ARGUMENT: chains[0].weight",
                                0),
            0u)
      << r.stderr_text;
  EXPECT_NE(r.stderr_text.find(", got 2"), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("(this call's chains[0] is line 3)"),
            std::string::npos)
      << r.stderr_text;

  r = Ik({"joints", "--in", "-"}, input);
  EXPECT_EQ(r.exit_code, 1) << r.stderr_text;
  EXPECT_EQ(r.stdout_text, "");
  EXPECT_EQ(r.stderr_text.rfind("ik: SolveJointsBatch failed: "
                                "INVALID_ARGUMENT: chains[1].weight",
                                0),
            0u)
      << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("(this call's chains[0] is line 1)"),
            std::string::npos)
      << r.stderr_text;
}

TEST_F(IkClientJointsTest, UsageErrorsExitTwoAndSendNothing) {
  struct Case {
    std::vector<std::string> args;
    std::string stdin_text;
    std::string message;  // a prefix of stderr
  };
  for (const Case& c : std::vector<Case>{
           {{"joints", "--in", "-"},
            "{\"target\": {}}\nnot json\n",
            "ik: stdin: line 2: not a JSON ik.v1.SolveJointsRequest: "},
           {{"joints", "--in", "-", "--chunk-size", "0"},
            "",
            "ik: --chunk-size: "},
           {{"joints", "--in", "/nonexistent/chains.jsonl"},
            "",
            "ik: --in: cannot open '/nonexistent/chains.jsonl'"},
           {{"joints"}, "", "ik: --in is required"}}) {
    const ProcessResult r = Ik(c.args, c.stdin_text);
    EXPECT_EQ(r.exit_code, 2) << c.message << "\n" << r.stderr_text;
    EXPECT_EQ(r.stdout_text, "");
    EXPECT_EQ(r.stderr_text.rfind(c.message, 0), 0u) << r.stderr_text;
  }
}

TEST_F(IkClientJointsTest, HelpShowsTheInputAndOutput) {
  const ProcessResult r = IkAt({"joints", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.stdout_text.find("SolveJointsRequest per line"),
            std::string::npos)
      << r.stdout_text;
  EXPECT_NE(r.stdout_text.find("--chunk-size"), std::string::npos);
  const ProcessResult unknown = IkAt({"jionts"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.stderr_text.find("batch3 or joints"), std::string::npos)
      << unknown.stderr_text;
}

}  // namespace
}  // namespace ik::client
