// ikd's transport security: which mode the --tls-* flags ask for, and the
// gRPC server credentials for it, read from the PEM files they name.
#ifndef IK_SERVER_TLS_CREDENTIALS_H_
#define IK_SERVER_TLS_CREDENTIALS_H_

#include <memory>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "grpcpp/security/server_credentials.h"

namespace ik::server {

enum class TlsMode {
  // Plaintext; ikd owns the listener (server/transport/grpc_listener.h).
  kOff,
  // TLS with --tls-cert and --tls-key; gRPC owns the listener.
  kTls,
  // TLS that also requires a client certificate signed by --tls-client-ca.
  kMutualTls,
};

// The PEM files of ikd's --tls-* flags (ServerOptions::tls_cert, tls_key,
// tls_client_ca); an empty path is a flag not given.
struct TlsFiles {
  std::string cert;
  std::string key;
  std::string client_ca;
};

// "off", "tls" or "mtls": the spelling of ikd's startup line ("tls=mtls").
std::string_view TlsModeName(TlsMode mode);

// The mode `files` ask for: none set is kOff, cert with key kTls, both plus
// client_ca kMutualTls. Any other
// combination is INVALID_ARGUMENT naming the flag and its value
// ("--tls-key 'k.pem' given without --tls-cert"). Reads no file.
absl::StatusOr<TlsMode> TlsModeFor(const TlsFiles& files);

// Insecure credentials for kOff; for kTls and kMutualTls, SSL credentials
// from `files` (client certificates requested and
// verified for kMutualTls). A file that cannot be read or holds no PEM block
// is INVALID_ARGUMENT naming the flag and the path ("cannot read --tls-cert
// file 'x': No such file or directory"). A key that does not match its
// certificate is not detected here: gRPC refuses it when the server starts.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    TlsMode mode, const TlsFiles& files);

}  // namespace ik::server

#endif  // IK_SERVER_TLS_CREDENTIALS_H_
