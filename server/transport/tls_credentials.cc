// The TLS mode from the --tls-* flags and the credentials for it; see
// tls_credentials.h.
#include "server/transport/tls_credentials.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

namespace ik::server {
namespace {

// The contents of the PEM file `path` given to `flag`; the error names both.
absl::StatusOr<std::string> ReadPemFile(const char* flag,
                                        const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::InvalidArgumentError(std::string("cannot read ") + flag +
                                      " file '" + path +
                                      "': " + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return absl::InvalidArgumentError(std::string("cannot read ") + flag +
                                      " file '" + path +
                                      "': " + std::strerror(errno));
  }
  std::string pem = text.str();
  if (pem.find("-----BEGIN ") == std::string::npos) {
    return absl::InvalidArgumentError(std::string(flag) + " file '" + path +
                                      "' holds no PEM block (-----BEGIN ...)");
  }
  return pem;
}

}  // namespace

std::string_view TlsModeName(TlsMode mode) {
  switch (mode) {
    case TlsMode::kOff:
      return "off";
    case TlsMode::kTls:
      return "tls";
    case TlsMode::kMutualTls:
      return "mtls";
  }
  return "unknown";
}

absl::StatusOr<TlsMode> TlsModeFor(const TlsFiles& files) {
  const bool has_cert = !files.cert.empty();
  const bool has_key = !files.key.empty();
  const bool has_ca = !files.client_ca.empty();
  if (has_key && !has_cert) {
    return absl::InvalidArgumentError("--tls-key '" + files.key +
                                      "' given without --tls-cert");
  }
  if (has_cert && !has_key) {
    return absl::InvalidArgumentError("--tls-cert '" + files.cert +
                                      "' given without --tls-key");
  }
  if (has_ca && !has_cert) {
    return absl::InvalidArgumentError(
        "--tls-client-ca '" + files.client_ca +
        "' needs --tls-cert and --tls-key (mutual TLS is TLS)");
  }
  if (!has_cert) return TlsMode::kOff;
  return has_ca ? TlsMode::kMutualTls : TlsMode::kTls;
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    TlsMode mode, const TlsFiles& files) {
  if (mode == TlsMode::kOff) return grpc::InsecureServerCredentials();
  const bool mutual = mode == TlsMode::kMutualTls;
  absl::StatusOr<std::string> cert = ReadPemFile("--tls-cert", files.cert);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadPemFile("--tls-key", files.key);
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions ssl(
      mutual ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
             : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  if (mutual) {
    absl::StatusOr<std::string> client_ca =
        ReadPemFile("--tls-client-ca", files.client_ca);
    if (!client_ca.ok()) return client_ca.status();
    ssl.pem_root_certs = *std::move(client_ca);
  }
  ssl.pem_key_cert_pairs.push_back(
      {.private_key = *std::move(key), .cert_chain = *std::move(cert)});
  return grpc::SslServerCredentials(ssl);
}

}  // namespace ik::server
