// One reading of a listen address and one way to bind it, for every port
// ikd opens (plaintext gRPC in grpc_listener.h, the HTTP gateway and
// /metrics in http_server.h), so that --listen, --http-listen and
// --metrics-listen mean the same thing.
//
// The binding rule: every address the host resolves to is bound, all on one
// port (the first address's, when port 0 asks for a free one). "localhost"
// is therefore bound on 127.0.0.1 and on ::1 where the host has both, and a
// client that resolves it either way reaches ikd. An empty host, "0.0.0.0",
// "::" and "[::]" mean every address: one dual-stack IPv6 socket, or IPv4
// only when the host has no IPv6.
#ifndef IK_SERVER_LISTEN_ADDRESS_H_
#define IK_SERVER_LISTEN_ADDRESS_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace ik::server {

struct ListenAddress {
  // Without the brackets of "[v6]"; empty for every address.
  std::string host;
  // Digits only (no service names); "0" asks for a free port.
  std::string port;
};

// "host:port", "[v6]:port" or ":port". INVALID_ARGUMENT ("expected
// host:port") without a ':' or a port.
absl::StatusOr<ListenAddress> ParseListenAddress(std::string_view text);

// The host part of `text` as written, brackets kept ("[::1]" for
// "[::1]:0"): what an address shown back to the user starts with.
std::string ListenHostAsWritten(std::string_view text);

struct BoundSockets {
  // Listening, non-blocking, close-on-exec sockets with SO_REUSEADDR, one
  // per address bound (the caller owns them).
  std::vector<int> fds;
  // The port every one of them listens on.
  int port = 0;
};

// Binds and listens on every address of `address` (the rule above) with
// `backlog`. On any failure nothing stays open and the status is
// UNAVAILABLE with the resolver's or the socket call's reason alone
// ("Address already in use"); the caller names the port and the address.
absl::StatusOr<BoundSockets> BindListenAddress(const ListenAddress& address,
                                               int backlog);

}  // namespace ik::server

#endif  // IK_SERVER_LISTEN_ADDRESS_H_
