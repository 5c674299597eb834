// TLS and mutual TLS between the real ik and ikd binaries, with throwaway
// certificates made by tests/make_test_certs.sh; and the startup errors of
// bad TLS flags.
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/hardening_util.h"
#include "tests/process_util.h"

namespace ik {
namespace {

using testing::BinaryPath;
using ::testing::HasSubstr;
using testing::IkdProcess;
using testing::ProcessResult;
using testing::RunProcess;

class TlsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char pattern[] = "/tmp/ikd-tls-test-XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    dir_ = pattern;
    const ProcessResult made =
        RunProcess({"/bin/bash", testing::CertScriptPath(), dir_});
    ASSERT_EQ(made.exit_code, 0) << made.stderr_text;
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  static std::string File(const std::string& name) { return dir_ + "/" + name; }

  static std::vector<std::string> ServerTls() {
    return {"--tls-cert",       File("server.pem"), "--tls-key",
            File("server.key"), "--metrics-listen", ""};
  }
  static std::vector<std::string> ServerMtls() {
    std::vector<std::string> args = ServerTls();
    args.insert(args.end(), {"--tls-client-ca", File("ca.pem")});
    return args;
  }

  // `ik solve` of the classic triangle against `server`, with `flags`.
  static ProcessResult Solve(const std::string& server,
                             const std::vector<std::string>& flags) {
    std::vector<std::string> argv = {BinaryPath("client/ik"),
                                     "solve",
                                     "--upper",
                                     "104",
                                     "--lower",
                                     "185",
                                     "--target",
                                     "225,0",
                                     "--timeout-seconds",
                                     "5",
                                     "--server",
                                     server};
    argv.insert(argv.end(), flags.begin(), flags.end());
    return RunProcess(argv, "", std::chrono::seconds(30));
  }

  static std::vector<std::string> ClientCert(const std::string& name) {
    return {"--tls-cert", File(name + ".pem"), "--tls-key",
            File(name + ".key")};
  }

  static std::string dir_;
};

std::string TlsTest::dir_;

std::vector<std::string> Join(std::vector<std::string> a,
                              const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST_F(TlsTest, SolveOverTls) {
  IkdProcess ikd(ServerTls());
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  EXPECT_THAT(ikd.stderr_text(), HasSubstr(" tls=tls"));
  const ProcessResult result =
      Solve(ikd.grpc_address(), {"--tls-ca", File("ca.pem")});
  EXPECT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_THAT(result.stdout_text, HasSubstr("outcome:          REACHED"));
  // By name too: the certificate holds localhost and the loopback addresses.
  const std::string port =
      ikd.grpc_address().substr(ikd.grpc_address().rfind(':'));
  EXPECT_EQ(Solve("localhost" + port, {"--tls-ca", File("ca.pem")}).exit_code,
            0);
  // ik health and ik load take the same flags.
  const ProcessResult health =
      RunProcess({BinaryPath("client/ik"), "health", "--server",
                  ikd.grpc_address(), "--tls-ca", File("ca.pem")});
  EXPECT_EQ(health.exit_code, 0) << health.stderr_text;
  EXPECT_EQ(health.stdout_text, "SERVING\n");
  const ProcessResult load =
      RunProcess({BinaryPath("client/ik"), "load", "--rpc", "stream",
                  "--duration", "300ms", "--max-calls", "1000", "--server",
                  ikd.grpc_address(), "--tls-ca", File("ca.pem")});
  EXPECT_EQ(load.exit_code, 0) << load.stdout_text << load.stderr_text;
  EXPECT_THAT(load.stdout_text, HasSubstr("errors:       0"));
  EXPECT_EQ(ikd.Stop(SIGTERM), 0);
}

TEST_F(TlsTest, PlaintextClientCannotTalkToTlsPort) {
  IkdProcess ikd(ServerTls());
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  const ProcessResult result = Solve(ikd.grpc_address(), {});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr("Solve failed: UNAVAILABLE"));
}

TEST_F(TlsTest, TlsClientCannotTalkToPlaintextPort) {
  IkdProcess ikd({"--metrics-listen", ""});
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  EXPECT_THAT(ikd.stderr_text(), HasSubstr(" tls=off"));
  const ProcessResult result =
      Solve(ikd.grpc_address(), {"--tls-ca", File("ca.pem")});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr("Solve failed: UNAVAILABLE"));
}

TEST_F(TlsTest, ClientRefusesServerFromAnotherCaOrName) {
  IkdProcess ikd(ServerTls());
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  ProcessResult result =
      Solve(ikd.grpc_address(), {"--tls-ca", File("other-ca.pem")});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr("UNAVAILABLE"));
  result = Solve(ikd.grpc_address(), {"--tls-ca", File("ca.pem"),
                                      "--tls-server-name", "other.example"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr("other.example"));
  // The override does work for a name the certificate holds.
  result = Solve(ikd.grpc_address(), {"--tls-ca", File("ca.pem"),
                                      "--tls-server-name", "localhost"});
  EXPECT_EQ(result.exit_code, 0) << result.stderr_text;
}

TEST_F(TlsTest, MutualTlsAcceptsOnlyClientsWithACertificateFromItsCa) {
  IkdProcess ikd(ServerMtls());
  ASSERT_TRUE(ikd.ok()) << ikd.stderr_text();
  EXPECT_THAT(ikd.stderr_text(), HasSubstr(" tls=mtls"));
  const std::vector<std::string> trust = {"--tls-ca", File("ca.pem")};
  ProcessResult result =
      Solve(ikd.grpc_address(), Join(trust, ClientCert("client")));
  EXPECT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_THAT(result.stdout_text, HasSubstr("REACHED"));
  // No certificate.
  result = Solve(ikd.grpc_address(), trust);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr("UNAVAILABLE"));
  // A certificate from another CA.
  result = Solve(ikd.grpc_address(), Join(trust, ClientCert("other-client")));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr("UNAVAILABLE"));
  // Plaintext.
  EXPECT_EQ(Solve(ikd.grpc_address(), {}).exit_code, 1);
  // The server lives on for good clients.
  result = Solve(ikd.grpc_address(), Join(trust, ClientCert("client")));
  EXPECT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_EQ(ikd.Stop(SIGTERM), 0);
}

// ikd with `args` must fail to start: exit 1, and stderr has `expected`.
void ExpectStartupError(const std::vector<std::string>& args,
                        const std::string& expected) {
  std::vector<std::string> argv = {BinaryPath("server/ikd"), "--listen",
                                   "127.0.0.1:0", "--metrics-listen", ""};
  argv.insert(argv.end(), args.begin(), args.end());
  const ProcessResult result = RunProcess(argv, "", std::chrono::seconds(20));
  EXPECT_EQ(result.exit_code, 1) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr(expected));
  EXPECT_THAT(result.stderr_text, ::testing::Not(HasSubstr("ikd listening")));
}

TEST_F(TlsTest, BadServerTlsFlagsAreStartupErrorsNamingFlagAndFile) {
  const std::string cert = File("server.pem");
  const std::string key = File("server.key");
  const std::string missing = File("no-such.pem");
  ExpectStartupError({"--tls-key", key},
                     "--tls-key '" + key + "' given without --tls-cert");
  ExpectStartupError({"--tls-cert", cert},
                     "--tls-cert '" + cert + "' given without --tls-key");
  ExpectStartupError({"--tls-client-ca", File("ca.pem")},
                     "--tls-client-ca '" + File("ca.pem") +
                         "' needs --tls-cert and --tls-key");
  ExpectStartupError({"--tls-cert", missing, "--tls-key", key},
                     "cannot read --tls-cert file '" + missing +
                         "': No such file or directory");
  ExpectStartupError({"--tls-cert", cert, "--tls-key", missing},
                     "cannot read --tls-key file '" + missing + "'");
  ExpectStartupError(
      {"--tls-cert", cert, "--tls-key", key, "--tls-client-ca", missing},
      "cannot read --tls-client-ca file '" + missing + "'");
  // Readable, but not PEM (a directory reads as nothing).
  const std::string not_pem = File("not.pem");
  std::ofstream(not_pem) << "hello\n";
  ExpectStartupError({"--tls-cert", not_pem, "--tls-key", key},
                     "--tls-cert file '" + not_pem + "' holds no PEM block");
  ExpectStartupError({"--tls-cert", cert, "--tls-key", dir_},
                     "--tls-key file '" + dir_ + "'");
  // PEM, but a key that does not belong to the certificate.
  ExpectStartupError({"--tls-cert", cert, "--tls-key", File("client.key")},
                     "--tls-cert / --tls-key pair is not usable");
}

TEST_F(TlsTest, BadClientTlsFlagsAreUsageErrorsNamingFlagAndFile) {
  const std::string missing = File("no-such.pem");
  // Exit 2: nothing is sent, so no server is needed.
  ProcessResult result =
      Solve("127.0.0.1:1", {"--tls-cert", File("client.pem")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.stderr_text,
              HasSubstr("--tls-cert '" + File("client.pem") +
                        "' given without --tls-key"));
  result = Solve("127.0.0.1:1", {"--tls-key", File("client.key")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.stderr_text, HasSubstr("given without --tls-cert"));
  result = Solve("127.0.0.1:1", {"--tls-ca", missing});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.stderr_text,
              HasSubstr("--tls-ca: cannot read '" + missing +
                        "': No such file or directory"));
}

}  // namespace
}  // namespace ik
