#include "server/transport/tls_credentials.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace ik::server {
namespace {

using ::testing::HasSubstr;

// A path under the temporary directory that no other test process uses
// (CTest runs each test in its own process, several at once).
std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/tls_credentials_test." +
         std::to_string(getpid()) + "." + name;
}

// A file at TempPath(name) holding `text`, removed with this object.
class TempFile {
 public:
  TempFile(const std::string& name, const std::string& text)
      : path_(TempPath(name)) {
    std::ofstream(path_, std::ios::binary) << text;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  const std::string path_;
};

// Not a usable certificate, but PEM-shaped: enough for the checks here,
// which read files and leave the key pair to gRPC.
constexpr char kPemBlock[] =
    "-----BEGIN CERTIFICATE-----\nAAAA\n-----END CERTIFICATE-----\n";

TlsFiles TlsOptions(std::string cert, std::string key, std::string client_ca) {
  TlsFiles options;
  options.cert = std::move(cert);
  options.key = std::move(key);
  options.client_ca = std::move(client_ca);
  return options;
}

TEST(TlsModeTest, NamesAreTheStartupLineSpelling) {
  EXPECT_EQ(TlsModeName(TlsMode::kOff), "off");
  EXPECT_EQ(TlsModeName(TlsMode::kTls), "tls");
  EXPECT_EQ(TlsModeName(TlsMode::kMutualTls), "mtls");
}

TEST(TlsModeTest, FollowsFromWhichFilesAreGiven) {
  EXPECT_EQ(TlsModeFor(TlsOptions("", "", "")).value(), TlsMode::kOff);
  EXPECT_EQ(TlsModeFor(TlsOptions("c.pem", "k.pem", "")).value(),
            TlsMode::kTls);
  EXPECT_EQ(TlsModeFor(TlsOptions("c.pem", "k.pem", "ca.pem")).value(),
            TlsMode::kMutualTls);
}

struct BadCombination {
  const char* name;
  TlsFiles options;
  const char* message;
};

class TlsModeBadCombinationTest
    : public ::testing::TestWithParam<BadCombination> {};

TEST_P(TlsModeBadCombinationTest, IsInvalidArgumentNamingFlagAndValue) {
  const absl::StatusOr<TlsMode> mode = TlsModeFor(GetParam().options);
  EXPECT_EQ(mode.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(mode.status().message(), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Flags, TlsModeBadCombinationTest,
    ::testing::Values(
        BadCombination{"key_without_cert", TlsOptions("", "k.pem", ""),
                       "--tls-key 'k.pem' given without --tls-cert"},
        BadCombination{"cert_without_key", TlsOptions("c.pem", "", ""),
                       "--tls-cert 'c.pem' given without --tls-key"},
        BadCombination{"client_ca_without_cert", TlsOptions("", "", "ca.pem"),
                       "--tls-client-ca 'ca.pem' needs --tls-cert and "
                       "--tls-key (mutual TLS is TLS)"},
        BadCombination{"client_ca_and_key_without_cert",
                       TlsOptions("", "k.pem", "ca.pem"),
                       "--tls-key 'k.pem' given without --tls-cert"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(MakeServerCredentialsTest, PlaintextReadsNoFile) {
  const auto credentials = MakeServerCredentials(
      TlsMode::kOff, TlsOptions("/nonexistent/c.pem", "", ""));
  ASSERT_TRUE(credentials.ok()) << credentials.status();
  EXPECT_NE(*credentials, nullptr);
}

TEST(MakeServerCredentialsTest, PemFilesGiveTlsCredentials) {
  const TempFile cert("cert.pem", kPemBlock);
  const TempFile key("key.pem", kPemBlock);
  const TempFile ca("ca.pem", kPemBlock);
  for (TlsMode mode : {TlsMode::kTls, TlsMode::kMutualTls}) {
    const auto credentials = MakeServerCredentials(
        mode, TlsOptions(cert.path(), key.path(), ca.path()));
    ASSERT_TRUE(credentials.ok()) << credentials.status();
    EXPECT_NE(*credentials, nullptr);
  }
}

TEST(MakeServerCredentialsTest, UnreadableFileIsNamedWithItsFlag) {
  const TempFile pem_file("readable.pem", kPemBlock);
  const std::string& pem = pem_file.path();
  const std::string missing = TempPath("missing.pem");
  const struct {
    TlsMode mode;
    TlsFiles options;
    std::string message;
  } cases[] = {
      {TlsMode::kTls, TlsOptions(missing, pem, ""),
       "cannot read --tls-cert file '" + missing +
           "': No such file or directory"},
      {TlsMode::kTls, TlsOptions(pem, missing, ""),
       "cannot read --tls-key file '" + missing +
           "': No such file or directory"},
      {TlsMode::kMutualTls, TlsOptions(pem, pem, missing),
       "cannot read --tls-client-ca file '" + missing +
           "': No such file or directory"},
  };
  for (const auto& c : cases) {
    const auto credentials = MakeServerCredentials(c.mode, c.options);
    EXPECT_EQ(credentials.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(credentials.status().message(), c.message);
  }
}

TEST(MakeServerCredentialsTest, FileWithoutPemBlockIsRefused) {
  const TempFile pem_file("good.pem", kPemBlock);
  const TempFile der_file("cert.der", std::string("\x30\x82\x01", 3));
  const std::string& pem = pem_file.path();
  const std::string& der = der_file.path();
  const auto credentials =
      MakeServerCredentials(TlsMode::kTls, TlsOptions(der, pem, ""));
  EXPECT_EQ(credentials.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      credentials.status().message(),
      "--tls-cert file '" + der + "' holds no PEM block (-----BEGIN ...)");
  // The key is read after the certificate, so a bad key is named as such.
  const auto bad_key =
      MakeServerCredentials(TlsMode::kMutualTls, TlsOptions(pem, der, pem));
  EXPECT_THAT(std::string(bad_key.status().message()),
              HasSubstr("--tls-key file '"));
}

}  // namespace
}  // namespace ik::server
