// The ikd binary as a user runs it: startup line, --help, bad flags, signals.
#include <signal.h>

#include <regex>
#include <string>

#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "ik/v1/ik.grpc.pb.h"
#include "tests/process_util.h"

namespace ik {
namespace {

using testing::BinaryPath;
using testing::IkdProcess;
using testing::RunProcess;

TEST(IkdProcessTest, HelpListsEveryFlag) {
  const auto result = RunProcess({BinaryPath("server/ikd"), "--help"});
  EXPECT_EQ(result.exit_code, 0);
  for (const char* flag :
       {"--listen", "--metrics-listen", "--max-batch", "--max-chains",
        "--threads", "--grace-period-seconds"}) {
    EXPECT_NE(result.stdout_text.find(flag), std::string::npos) << flag;
  }
  EXPECT_NE(result.stdout_text.find("127.0.0.1:50051"), std::string::npos);
}

// 0.1.0's duration flags without their unit stay accepted, hidden, for one
// release: an installed /etc/default/ikd may still pass them.
TEST(IkdProcessTest, DurationFlagsWithoutSecondsAreHiddenAliases) {
  const auto help = RunProcess({BinaryPath("server/ikd"), "--help"});
  ASSERT_EQ(help.exit_code, 0);
  for (const std::string old_name :
       {"--grace-period", "--http-header-timeout", "--http-body-timeout",
        "--http-idle-timeout", "--http-write-timeout",
        "--metrics-header-timeout", "--metrics-body-timeout",
        "--metrics-idle-timeout", "--metrics-write-timeout"}) {
    EXPECT_NE(help.stdout_text.find(old_name + "-seconds"), std::string::npos)
        << old_name;
    EXPECT_FALSE(std::regex_search(help.stdout_text,
                                   std::regex(old_name + "(?!-seconds)")))
        << old_name << " is listed in --help";
    // A value too large for the new flag's own check proves the alias sets
    // the same option: the refusal names the new spelling.
    const auto too_long = RunProcess({BinaryPath("server/ikd"), "--listen",
                                      "127.0.0.1:0", old_name, "1e12"});
    EXPECT_NE(too_long.exit_code, 0) << old_name;
    EXPECT_NE(too_long.stderr_text.find(old_name + "-seconds must be"),
              std::string::npos)
        << too_long.stderr_text;
  }
  IkdProcess ikd({"--grace-period", "1", "--http-header-timeout", "3",
                  "--metrics-write-timeout", "4"});
  EXPECT_TRUE(ikd.ok()) << ikd.stderr_text();
}

TEST(IkdProcessTest, BadFlagValueExitsNonZeroNamingIt) {
  const auto result =
      RunProcess({BinaryPath("server/ikd"), "--max-batch", "0"});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.stderr_text.find("--max-batch"), std::string::npos)
      << result.stderr_text;
}

// --max-chains below 1, above its ceiling (3,787,333: the largest whose
// SolveJointsBatch limits fit gRPC's int) or not a number: ikd does not
// start, and says which flag and value.
TEST(IkdProcessTest, BadMaxChainsExitsNonZeroNamingItAndTheValue) {
  for (const char* value : {"0", "3787334", "-1", "many"}) {
    const auto result =
        RunProcess({BinaryPath("server/ikd"), "--max-chains", value});
    EXPECT_NE(result.exit_code, 0) << value;
    EXPECT_NE(result.stderr_text.find("--max-chains"), std::string::npos)
        << result.stderr_text;
    EXPECT_NE(result.stderr_text.find(value), std::string::npos)
        << result.stderr_text;
  }
}

TEST(IkdProcessTest, StartupLineNamesBoundLoopbackAddresses) {
  IkdProcess ikd;
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  EXPECT_TRUE(std::regex_match(ikd.grpc_address(),
                               std::regex(R"(127\.0\.0\.1:[1-9][0-9]*)")));
  EXPECT_TRUE(std::regex_match(ikd.metrics_address(),
                               std::regex(R"(127\.0\.0\.1:[1-9][0-9]*)")));
}

TEST(IkdProcessTest, MetricsCanBeDisabled) {
  IkdProcess ikd({"--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  EXPECT_EQ(ikd.metrics_address(), "");
}

TEST(IkdProcessTest, TakenPortIsAClearError) {
  IkdProcess first;
  ASSERT_TRUE(first.ok());
  const auto result =
      RunProcess({BinaryPath("server/ikd"), "--listen", first.grpc_address(),
                  "--metrics-listen", ""});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.stderr_text.find("cannot listen for gRPC on " +
                                    first.grpc_address()),
            std::string::npos)
      << result.stderr_text;
}

class IkdSignalTest : public ::testing::TestWithParam<int> {};

TEST_P(IkdSignalTest, StopsGracefullyWithExitZero) {
  IkdProcess ikd;
  ASSERT_TRUE(ikd.ok());
  // Serve one call first so shutdown happens on a used server.
  auto stub = v1::IkService::NewStub(grpc::CreateChannel(
      ikd.grpc_address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::seconds(10));
  v1::SolveRequest request;
  request.mutable_limb()->set_upper_length(1);
  request.mutable_limb()->set_lower_length(1);
  v1::SolveResponse response;
  ASSERT_TRUE(stub->Solve(&context, request, &response).ok());
  EXPECT_EQ(ikd.Stop(GetParam()), 0);
  EXPECT_NE(ikd.stderr_text().find("ikd: stopped"), std::string::npos)
      << ikd.stderr_text();
}

INSTANTIATE_TEST_SUITE_P(Signals, IkdSignalTest,
                         ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& param_info) {
                           return param_info.param == SIGTERM ? "SIGTERM"
                                                              : "SIGINT";
                         });

}  // namespace
}  // namespace ik
