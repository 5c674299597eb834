// How `ik` reaches the server: connection options, the one place a channel is
// created, per-call deadlines and the one-line RPC failure message.
#ifndef IK_CLIENT_CHANNEL_H_
#define IK_CLIENT_CHANNEL_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace ik::client {

// Transport security of a channel, with the PEM files already read (so that
// MakeChannel cannot fail on a file).
struct TlsOptions {
  bool enabled = false;     // false = plaintext; the rest is then unused.
  std::string ca_pem;       // Roots the server certificate must chain to; empty
                            // = gRPC's default roots.
  std::string cert_pem;     // Client certificate chain (mutual TLS), or empty.
  std::string key_pem;      // Its private key; set exactly when cert_pem is.
  std::string server_name;  // Name checked in the server certificate instead
                            // of the host of --server; empty = that host.
};

// The --tls, --tls-ca, --tls-cert, --tls-key and --tls-server-name values as
// typed (file paths, not contents).
struct TlsFlags {
  bool tls = false;
  std::string ca;
  std::string cert;
  std::string key;
  std::string server_name;
};

// TLS is on when any of the flags is given. Reads the files; the error names
// the flag and the file (or the flag missing its partner: --tls-cert and
// --tls-key go together).
absl::StatusOr<TlsOptions> LoadTlsOptions(const TlsFlags& flags);

// How a channel spreads calls over the addresses its target resolves to
// (--lb): gRPC's built-in policies.
enum class LoadBalancing {
  kPickFirst,   // gRPC's default: one address at a time.
  kRoundRobin,  // Every ready address in turn.
};

// Everything needed to open a channel and bound a call.
struct ConnectionOptions {
  // A gRPC target: host:port, ipv4:IP:PORT,IP:PORT,... (ParseServerTarget
  // makes that from a list) or a resolver URI such as dns:///NAME:PORT.
  std::string server = "127.0.0.1:50051";
  double timeout_seconds = 10.0;  // Per call; finite and > 0.
  TlsOptions tls;
  LoadBalancing load_balancing = LoadBalancing::kPickFirst;
};

// Creates a channel to `options.server` (TLS when options.tls.enabled) with
// an unlimited receive message size (large SolveBatch answers fit) and, for
// kRoundRobin, the default service config
// {"loadBalancingConfig":[{"round_robin":{}}]}. Never fails: connection and
// handshake problems show up as UNAVAILABLE on the first call.
std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionOptions& options);

// Sets `context`'s deadline to now + options.timeout_seconds.
void SetDeadline(const ConnectionOptions& options,
                 grpc::ClientContext* context);

// The canonical name of a status code, e.g. "INVALID_ARGUMENT"; "CODE_<n>"
// for a value outside the known set.
std::string StatusCodeName(grpc::StatusCode code);

// The one-line failure text (without "ik: "), e.g.
// "Solve failed: INVALID_ARGUMENT: limb.upper_length must be ...".
std::string RpcFailureMessage(std::string_view rpc, const grpc::Status& status);

}  // namespace ik::client

#endif  // IK_CLIENT_CHANNEL_H_
