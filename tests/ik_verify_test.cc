// ik-verify as a user runs it: against a real ikd (exit 0), against a
// deliberately faulty server (non-zero, the failing cases listed, each fault
// caught by the right check), in process, with case files, and with bad
// flags or no server (the "could not run" exit code). Its JSON must parse and
// its SVG must be well-formed XML with the expected elements. Also: ikd's
// live shadow verification counts a burst of calls.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "tests/process_util.h"

namespace ik {
namespace {

using nlohmann::json;
using testing::BinaryPath;
using testing::ProcessResult;
using testing::RunProcess;

constexpr int kExitFail = 1;
constexpr int kExitCouldNotRun = 2;
constexpr char kPython[] = "/usr/bin/python3";

ProcessResult RunVerify(
    std::vector<std::string> args,
    std::chrono::seconds timeout = std::chrono::seconds(120)) {
  args.insert(args.begin(), BinaryPath("verify_suite/ik-verify"));
  args.push_back("--quiet");
  return RunProcess(args, "", timeout);
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "ik_verify_test_" + std::to_string(getpid()) +
         "_" + name;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The ik-verify --json document, or null (with a test failure) if it does not
// parse.
json ReadJson(const std::string& path) {
  const json j = json::parse(ReadFile(path), nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << path << " is not valid JSON";
  return j.is_discarded() ? json() : j;
}

// Element counts of a well-formed XML file, parsed by python3's xml.etree; a
// parse error fails the test.
std::map<std::string, int> XmlElementCounts(const std::string& path) {
  std::map<std::string, int> counts;
  if (access(kPython, X_OK) != 0) {
    ADD_FAILURE() << "no " << kPython << " to parse the SVG";
    return counts;
  }
  const ProcessResult r = RunProcess(
      {kPython, "-c",
       "import collections, sys, xml.etree.ElementTree as ET\n"
       "root = ET.parse(sys.argv[1]).getroot()\n"
       "assert root.tag == '{http://www.w3.org/2000/svg}svg', root.tag\n"
       "c = collections.Counter(e.tag.split('}')[-1] for e in root.iter())\n"
       "for k, v in sorted(c.items()): print(k, v)\n",
       path});
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  std::istringstream lines(r.stdout_text);
  std::string tag;
  int n;
  while (lines >> tag >> n) counts[tag] = n;
  return counts;
}

// Checks the JSON and SVG of a finished run of `cases` cases.
void ExpectOutputs(const std::string& json_path, const std::string& svg_path,
                   std::size_t cases, std::size_t failed) {
  const json j = ReadJson(json_path);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["tool"], "ik-verify");
  EXPECT_EQ(j["cases_total"], cases);
  EXPECT_EQ(j["cases_failed"], failed);
  ASSERT_EQ(j["cases"].size(), cases);
  EXPECT_EQ(j["summary"].size(), 7u);
  for (const json& c : j["cases"]) {
    ASSERT_TRUE(c.contains("edge_class"));
    ASSERT_TRUE(c.contains("paths"));
    // No path at all only when every path was skipped (a server without
    // SolveJoints).
    EXPECT_FALSE(c["paths"].empty() && c["skipped_paths"].empty()) << c.dump();
  }
  const std::map<std::string, int> svg = XmlElementCounts(svg_path);
  EXPECT_EQ(svg.count("svg"), 1u);
  EXPECT_GE(svg.count("circle") ? svg.at("circle") : 0, 10);
  EXPECT_GE(svg.count("path") ? svg.at("path") : 0, 2);  // annulus, root
  EXPECT_GE(svg.count("text") ? svg.at("text") : 0, 2);  // legend, titles
  if (failed > 0) {
    // Failures are crossed out and labelled.
    EXPECT_NE(ReadFile(svg_path).find("class=\"failure\""), std::string::npos);
    EXPECT_NE(ReadFile(svg_path).find("class=\"label\""), std::string::npos);
  }
}

// Every feature row (limits, stretch, soften, 3D...) of a passing run has
// cases, all passed; 3D and feature cases are part of the default run.
void ExpectEveryFeatureCoveredAndPassing(const json& j) {
  ASSERT_TRUE(j.contains("feature_summary")) << "no feature_summary";
  std::set<std::string> seen;
  for (const json& row : j["feature_summary"]) {
    const std::string feature = row["feature"];
    seen.insert(feature);
    EXPECT_GT(row["cases"].get<std::size_t>(), 0u) << feature;
    EXPECT_EQ(row["passed"], row["cases"]) << feature;
    EXPECT_EQ(row["failed"], 0u) << feature;
  }
  EXPECT_EQ(seen,
            (std::set<std::string>{"planar", "limits", "stretch", "soften",
                                   "3d", "3d_stretch", "3d_soften", "3d_limits",
                                   "joints", "total"}));
  std::size_t spatial = 0, limited = 0, features = 0;
  for (const json& c : j["cases"]) {
    const std::string feature = c["feature"];
    if (feature != "planar") ++features;
    if (c.contains("case3")) ++spatial;
    // A case whose every path was skipped has no expectation.
    if (c.value("expected", "") == "limited") ++limited;
    // SolveBatch cannot carry limits, stretch or soften: recorded, not
    // silently left out.
    if (feature == "limits" || feature == "stretch" || feature == "soften") {
      EXPECT_EQ(c["skipped_paths"], json::array({"SolveBatch"})) << c.dump();
    }
  }
  EXPECT_GT(spatial, 0u);
  EXPECT_GT(limited, 0u);
  EXPECT_GT(features, spatial);
}

// The names of the checks that failed anywhere in the run, per path.
std::map<std::string, std::set<std::string>> FailedChecks(const json& j) {
  std::map<std::string, std::set<std::string>> checks;
  for (const json& c : j["cases"]) {
    for (const json& p : c["paths"]) {
      if (!p.contains("failures")) continue;
      for (const json& f : p["failures"]) {
        checks[p["rpc"]].insert(f["check"].get<std::string>());
      }
    }
    if (!c["disagreements"].empty()) checks["agreement"].insert("agreement");
  }
  return checks;
}

// tests/faulty_ikd on an ephemeral loopback port, killed on destruction.
class FaultyServer {
 public:
  explicit FaultyServer(const std::string& fault) {
    int err[2];
    if (pipe(err) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(err[1], STDERR_FILENO);
      const int devnull = open("/dev/null", O_RDWR);
      dup2(devnull, STDIN_FILENO);
      dup2(devnull, STDOUT_FILENO);
      for (int fd = 3; fd < 1024; ++fd) close(fd);
      const std::string binary = BinaryPath("tests/faulty_ikd");
      execl(binary.c_str(), binary.c_str(), "--listen", "127.0.0.1:0",
            "--fault", fault.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(err[1]);
    const std::regex line(R"(faulty_ikd listening grpc=(\S+))");
    std::string text;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::seconds(20);
    char buffer[1024];
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{err[0], POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = read(err[0], buffer, sizeof buffer);
      if (n <= 0) break;
      text.append(buffer, static_cast<std::size_t>(n));
      std::smatch match;
      if (std::regex_search(text, match, line)) {
        address_ = match[1];
        break;
      }
    }
    close(err[0]);
  }
  ~FaultyServer() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  FaultyServer(const FaultyServer&) = delete;
  FaultyServer& operator=(const FaultyServer&) = delete;

  const std::string& address() const { return address_; }

 private:
  pid_t pid_ = -1;
  std::string address_;
};

TEST(IkVerifyTest, InProcessCatalogueAndRandomPass) {
  const std::string json_path = TempPath("in_process.json");
  const std::string svg_path = TempPath("in_process.svg");
  const ProcessResult r =
      RunVerify({"--in-process", "--random", "3000", "--seed", "11", "--json",
                 json_path, "--svg", svg_path});
  EXPECT_EQ(r.exit_code, 0) << r.stdout_text << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("outcome class"), std::string::npos);
  EXPECT_NE(r.stdout_text.find("total"), std::string::npos);
  const json j = ReadJson(json_path);
  ASSERT_TRUE(j.is_object());
  const std::size_t total = j["cases_total"];
  EXPECT_GT(total, 3000u);
  ExpectOutputs(json_path, svg_path, total, 0);
  ExpectEveryFeatureCoveredAndPassing(j);
  EXPECT_NE(r.stdout_text.find("3d_stretch"), std::string::npos);
  // The joint-frame catalogue, answered by SolveTwoBoneJoints, with the
  // request and the claim's corrections and frames in the report.
  std::size_t joints = 0;
  std::set<std::string> outcomes;
  for (const json& c : j["cases"]) {
    if (c["feature"] != "joints") continue;
    ++joints;
    EXPECT_TRUE(c.contains("joints_case")) << c.dump();
    ASSERT_EQ(c["paths"].size(), 1u) << c.dump();
    EXPECT_EQ(c["paths"][0]["rpc"], "SolveJoints");
    EXPECT_TRUE(c["paths"][0]["claim"].contains("root_correction"));
    EXPECT_TRUE(c["paths"][0]["claim"].contains("end_joint"));
    outcomes.insert(c["expected"].get<std::string>());
  }
  EXPECT_GE(joints, 30u);
  EXPECT_EQ(outcomes.size(), 6u) << "every outcome, limited included";
  EXPECT_NE(r.stdout_text.find("joints"), std::string::npos);
}

TEST(IkVerifyTest, RealIkdPassesThroughAllThreeRpcs) {
  testing::IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const std::string json_path = TempPath("ikd.json");
  const std::string svg_path = TempPath("ikd.svg");
  const ProcessResult r =
      RunVerify({"--server", ikd.grpc_address(), "--random", "1000", "--json",
                 json_path, "--svg", svg_path});
  EXPECT_EQ(r.exit_code, 0) << r.stdout_text << r.stderr_text;
  const json j = ReadJson(json_path);
  ASSERT_TRUE(j.is_object());
  std::set<std::string> rpcs;
  for (const json& c : j["cases"]) {
    for (const json& p : c["paths"]) {
      rpcs.insert(p["rpc"].get<std::string>());
      EXPECT_TRUE(p["answered"].get<bool>()) << c.dump();
    }
  }
  // SolveJoints and SolveJointsBatch answer joint-frame cases; an ikd that
  // answers them UNIMPLEMENTED has them listed as skipped, never failed.
  std::size_t joints = 0, joints_answered = 0;
  for (const json& c : j["cases"]) {
    if (c["feature"] != "joints") continue;
    ++joints;
    if (c["paths"].empty()) {
      EXPECT_EQ(c["skipped_paths"],
                json::array({"SolveJoints", "SolveJointsBatch"}))
          << c.dump();
    } else {
      ++joints_answered;
    }
  }
  EXPECT_GT(joints, 0u);
  std::set<std::string> expected_rpcs{"Solve", "SolveBatch", "SolveStream",
                                      "Solve3", "Solve3Stream"};
  if (joints_answered > 0) {
    EXPECT_EQ(joints_answered, joints);
    expected_rpcs.insert({"SolveJoints", "SolveJointsBatch"});
  }
  EXPECT_EQ(rpcs, expected_rpcs);
  ExpectOutputs(json_path, svg_path, j["cases_total"], 0);
  ExpectEveryFeatureCoveredAndPassing(j);
}

TEST(IkVerifyTest, FaultlessFaultyServerPasses) {
  FaultyServer server("none");
  ASSERT_FALSE(server.address().empty());
  const std::string json_path = TempPath("faultless.json");
  const ProcessResult r = RunVerify(
      {"--server", server.address(), "--random", "200", "--json", json_path});
  EXPECT_EQ(r.exit_code, 0) << r.stdout_text << r.stderr_text;
  // faulty_ikd serves SolveJoints and SolveJointsBatch: every joint-frame
  // case comes back through both, verified and in agreement.
  const json j = ReadJson(json_path);
  std::size_t joints = 0;
  for (const json& c : j["cases"]) {
    if (c["feature"] != "joints") continue;
    ++joints;
    std::set<std::string> rpcs;
    for (const json& p : c["paths"]) {
      rpcs.insert(p["rpc"].get<std::string>());
      EXPECT_TRUE(p["passed"].get<bool>()) << c.dump();
    }
    EXPECT_EQ(rpcs, (std::set<std::string>{"SolveJoints", "SolveJointsBatch"}))
        << c.dump();
  }
  EXPECT_GE(joints, 30u);
}

struct FaultCase {
  const char* fault;
  const char* rpc;    // a path whose answers must fail...
  const char* check;  // ...this check
};

void PrintTo(const FaultCase& f, std::ostream* out) { *out << f.fault; }

class FaultyServerTest : public ::testing::TestWithParam<FaultCase> {};

TEST_P(FaultyServerTest, FailsListingTheCasesAndTheCheck) {
  FaultyServer server(GetParam().fault);
  ASSERT_FALSE(server.address().empty());
  const std::string json_path =
      TempPath(std::string(GetParam().fault) + ".json");
  const std::string svg_path = TempPath(std::string(GetParam().fault) + ".svg");
  const ProcessResult r =
      RunVerify({"--server", server.address(), "--random", "200", "--json",
                 json_path, "--svg", svg_path});
  EXPECT_EQ(r.exit_code, kExitFail) << r.stdout_text << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("failing case"), std::string::npos)
      << r.stdout_text;
  EXPECT_NE(r.stdout_text.find("  FAIL "), std::string::npos) << r.stdout_text;
  EXPECT_NE(r.stdout_text.find(GetParam().check), std::string::npos)
      << r.stdout_text;
  const json j = ReadJson(json_path);
  ASSERT_TRUE(j.is_object());
  EXPECT_GT(j["cases_failed"].get<std::size_t>(), 0u);
  const auto checks = FailedChecks(j);
  ASSERT_TRUE(checks.contains(GetParam().rpc)) << j["summary"].dump();
  EXPECT_TRUE(checks.at(GetParam().rpc).contains(GetParam().check))
      << GetParam().rpc;
  ExpectOutputs(json_path, svg_path, j["cases_total"], j["cases_failed"]);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, FaultyServerTest,
    ::testing::Values(
        FaultCase{"opposite_bend", "Solve", "bend"},
        FaultCase{"angle_offset", "SolveStream", "reached_miss"},
        FaultCase{"reached_miss", "SolveBatch", "reached_miss"},
        FaultCase{"too_close_as_reached", "Solve", "outcome"},
        FaultCase{"miss_distance", "SolveStream", "miss_distance"},
        FaultCase{"positions", "SolveBatch", "forward_kinematics"},
        FaultCase{"nan", "Solve", "finite"},
        FaultCase{"ignore_limits", "Solve", "limits"},
        FaultCase{"spatial_elbow_angle", "Solve3Stream", "elbow_angle"},
        FaultCase{"joints_twist", "SolveJointsBatch", "pole_plane"},
        // Only SolveBatch is wrong: the paths disagree, and it alone fails.
        FaultCase{"batch_only", "agreement", "agreement"}),
    [](const ::testing::TestParamInfo<FaultCase>& param_info) {
      return std::string(param_info.param.fault);
    });

TEST(IkVerifyTest, BatchOnlyFaultFailsOnlyTheBatchPath) {
  FaultyServer server("batch_only");
  ASSERT_FALSE(server.address().empty());
  const std::string json_path = TempPath("batch_only_paths.json");
  const ProcessResult r =
      RunVerify({"--server", server.address(), "--no-catalogue", "--random",
                 "100", "--json", json_path});
  EXPECT_EQ(r.exit_code, kExitFail);
  const auto checks = FailedChecks(ReadJson(json_path));
  EXPECT_FALSE(checks.contains("Solve"));
  EXPECT_FALSE(checks.contains("SolveStream"));
  EXPECT_TRUE(checks.contains("SolveBatch"));
}

// Drops what depends on timing (keys ending in "seconds") or on the thread
// count, so that two runs of the same cases compare equal.
json WithoutTimings(json j) {
  if (j.is_object()) {
    json out = json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& key = it.key();
      const bool timing =
          key.size() >= 7 && key.compare(key.size() - 7, 7, "seconds") == 0;
      if (!timing && key != "verify_threads") {
        out[key] = WithoutTimings(it.value());
      }
    }
    return out;
  }
  if (j.is_array()) {
    json out = json::array();
    for (json& e : j) out.push_back(WithoutTimings(std::move(e)));
    return out;
  }
  return j;
}

TEST(IkVerifyTest, ThreadCountDoesNotChangeAnyVerdict) {
  // More threads than cores, so blocks interleave; every feature is in the
  // mix (limits and 3D cost more than planar cases, so blocks finish out of
  // order).
  const std::string one = TempPath("threads_1.json");
  const std::string many = TempPath("threads_5.json");
  const ProcessResult r1 =
      RunVerify({"--in-process", "--random", "1500", "--seed", "5", "--threads",
                 "1", "--json", one});
  const ProcessResult r5 =
      RunVerify({"--in-process", "--random", "1500", "--seed", "5", "--threads",
                 "5", "--json", many});
  ASSERT_EQ(r1.exit_code, 0) << r1.stdout_text << r1.stderr_text;
  ASSERT_EQ(r5.exit_code, 0) << r5.stdout_text << r5.stderr_text;
  EXPECT_NE(r5.stdout_text.find("on 5 threads"), std::string::npos)
      << r5.stdout_text;
  const json a = ReadJson(one);
  const json b = ReadJson(many);
  EXPECT_EQ(a["run"]["verify_threads"], 1);
  EXPECT_EQ(b["run"]["verify_threads"], 5);
  EXPECT_EQ(WithoutTimings(a), WithoutTimings(b));
}

TEST(IkVerifyTest, PlanarMixAddsOnlyPlanarRandomCases) {
  const std::string path = TempPath("mix_planar.json");
  const ProcessResult r =
      RunVerify({"--in-process", "--no-catalogue", "--random", "400", "--mix",
                 "planar", "--json", path});
  ASSERT_EQ(r.exit_code, 0) << r.stdout_text << r.stderr_text;
  const json j = ReadJson(path);
  ASSERT_EQ(j["cases"].size(), 400u);
  for (const json& c : j["cases"]) EXPECT_EQ(c["feature"], "planar") << c;
}

TEST(IkVerifyTest, NoServerCouldNotRun) {
  // Port 1 on loopback: nothing listens there.
  const ProcessResult r =
      RunVerify({"--server", "127.0.0.1:1", "--connect-timeout-seconds", "1",
                 "--random", "5"});
  EXPECT_EQ(r.exit_code, kExitCouldNotRun) << r.stdout_text << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("cannot connect"), std::string::npos)
      << r.stderr_text;
}

// 0.1.0's --connect-timeout and --deadline stay hidden aliases of the
// -seconds flags for one release.
TEST(IkVerifyTest, DurationFlagsWithoutSecondsAreHiddenAliases) {
  const ProcessResult old_names =
      RunVerify({"--server", "127.0.0.1:1", "--connect-timeout", "1",
                 "--deadline", "5", "--random", "5"});
  EXPECT_EQ(old_names.exit_code, kExitCouldNotRun)
      << old_names.stdout_text << old_names.stderr_text;
  EXPECT_NE(old_names.stderr_text.find("cannot connect"), std::string::npos)
      << old_names.stderr_text;
  const ProcessResult help = RunVerify({"--help"});
  for (const std::string name : {"--connect-timeout", "--deadline"}) {
    EXPECT_NE(help.stdout_text.find(name + "-seconds"), std::string::npos);
    EXPECT_FALSE(
        std::regex_search(help.stdout_text, std::regex(name + "(?!-seconds)")))
        << name << " is listed in --help";
  }
}

TEST(IkVerifyTest, BadFlagsCouldNotRun) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{
           {},
           {"--in-process", "--server", "127.0.0.1:1"},
           {"--in-process", "--engine", "bogus"},
           {"--in-process", "--mix", "spatial"},
           {"--in-process", "--threads", "-1"},
           {"--in-process", "--random", "minus-one"},
           {"--in-process", "--cases", "/nonexistent/cases.csv"},
           {"--in-process", "--no-catalogue"},
           {"--in-process", "--json", "/nonexistent/dir/out.json"}}) {
    const ProcessResult r = RunVerify(args);
    std::string joined;
    for (const std::string& a : args) joined += a + " ";
    EXPECT_EQ(r.exit_code, kExitCouldNotRun) << joined << "\n" << r.stderr_text;
  }
  EXPECT_EQ(RunVerify({"--help"}).exit_code, 0);
}

TEST(IkVerifyTest, CaseFilesInBothFormats) {
  const std::string csv = TempPath("cases.csv");
  const std::string jsonl = TempPath("cases.jsonl");
  std::ofstream(csv) << "name,upper,lower,target_x,target_y,bend\n"
                        "classic,104,185,225,0,negative\n"
                        "far,104,185,-1e6,3,positive\n";
  std::ofstream(jsonl)
      << R"({"name":"at_root","upper":1,"lower":2,"target_x":0,"target_y":-0.0})"
      << "\n"
      << R"({"name":"stretched","upper":1,"lower":2,"target_x":0,"target_y":3,)"
      << R"("root_x":5,"root_y":-0.0,"ref_x":0,"ref_y":1})"
      << "\n";
  for (const std::string& file : {csv, jsonl}) {
    const ProcessResult r =
        RunVerify({"--in-process", "--no-catalogue", "--cases", file});
    EXPECT_EQ(r.exit_code, 0) << r.stdout_text << r.stderr_text;
    EXPECT_NE(r.stdout_text.find("2 from file"), std::string::npos)
        << r.stdout_text;
  }
  const std::string broken = TempPath("broken.csv");
  std::ofstream(broken) << "upper,lower,target_x,target_y\n1,-1,0,0\n";
  const ProcessResult r =
      RunVerify({"--in-process", "--no-catalogue", "--cases", broken});
  EXPECT_EQ(r.exit_code, kExitCouldNotRun);
  EXPECT_NE(r.stderr_text.find("line 2"), std::string::npos) << r.stderr_text;
}

// --- ikd's live shadow verification ------------------------------------------

// The sample's value, or -1 when the scrape failed or the sample is absent.
double ScrapeSample(const std::string& address, const std::string& sample) {
  const testing::Samples samples = testing::ScrapeMetrics(address);
  const auto it = samples.find(sample);
  return it == samples.end() ? -1 : it->second;
}

TEST(ShadowVerificationTest, EverySampledCallIsVerifiedOrCountedAsDropped) {
  testing::IkdProcess ikd({"--verify-sample", "1"});
  ASSERT_TRUE(ikd.ok()) << "ikd did not start with --verify-sample 1:\n"
                        << ikd.stderr_text();
  ASSERT_FALSE(ikd.metrics_address().empty());
  const std::string pass = "ik_verifications_total{result=\"pass\"}";
  const std::string fail = "ik_verifications_total{result=\"fail\"}";
  const std::string dropped = "ik_verification_dropped_total";
  ASSERT_GE(ScrapeSample(ikd.metrics_address(), pass), 0)
      << "ikd exports no " << pass;
  const double pass0 = ScrapeSample(ikd.metrics_address(), pass);
  const double dropped0 = ScrapeSample(ikd.metrics_address(), dropped);

  auto stub = v1::IkService::NewStub(grpc::CreateChannel(
      ikd.grpc_address(), grpc::InsecureChannelCredentials()));
  constexpr int kSolves = 300;
  constexpr int kBatchTargets = 200;
  for (int i = 0; i < kSolves; ++i) {
    v1::SolveRequest request;
    request.mutable_limb()->set_upper_length(104);
    request.mutable_limb()->set_lower_length(185);
    request.mutable_target()->set_x(-300 + 2 * i);
    request.mutable_target()->set_y(0.5 * i);
    request.set_bend(i % 2 ? v1::BEND_NEGATIVE : v1::BEND_POSITIVE);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::seconds(10));
    v1::SolveResponse response;
    ASSERT_TRUE(stub->Solve(&context, request, &response).ok());
  }
  v1::SolveBatchRequest batch;
  batch.mutable_limb()->set_upper_length(2);
  batch.mutable_limb()->set_lower_length(1);
  for (int i = 0; i < kBatchTargets; ++i) {
    batch.add_target_x(-4 + 0.04 * i);
    batch.add_target_y(1);
  }
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::seconds(10));
  v1::SolveBatchResponse batch_response;
  ASSERT_TRUE(stub->SolveBatch(&context, batch, &batch_response).ok());

  constexpr double kCalls = kSolves + kBatchTargets;
  double verified = 0, lost = 0;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    verified = ScrapeSample(ikd.metrics_address(), pass) - pass0 +
               std::max(0.0, ScrapeSample(ikd.metrics_address(), fail));
    lost = ScrapeSample(ikd.metrics_address(), dropped) - dropped0;
    if (verified + lost >= kCalls) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(ScrapeSample(ikd.metrics_address(), fail), 0);
  EXPECT_EQ(ScrapeSample(ikd.metrics_address(), pass) - pass0 + lost, kCalls);
  EXPECT_GT(ScrapeSample(ikd.metrics_address(),
                         "ik_verification_duration_seconds_count"),
            0);
  ikd.Stop(SIGTERM);
  EXPECT_EQ(ikd.stderr_text().find("ik_verification_failure"),
            std::string::npos)
      << ikd.stderr_text();
}

}  // namespace
}  // namespace ik
