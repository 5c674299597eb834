// "At the cap, the connection that has waited longest makes room": one
// admission rule for both ports with connection caps, so that connections
// that never get going (silent, or stalled before their first request)
// cannot lock out clients that do. The gRPC listener (grpc_listener.h)
// evicts the oldest connection still in its HTTP/2 handshake; the HTTP
// server (http_server.h) the one waiting longest for a request.
#ifndef IK_SERVER_WAITING_CONNECTIONS_H_
#define IK_SERVER_WAITING_CONNECTIONS_H_

#include <string_view>

#include "server/transport/connection_limiter.h"

namespace ik::server {

// `limiter.TryAdmit(client_address)`, except that at the total cap
// `close_longest_waiting()` is called: it closes the connection that has
// waited longest (calling limiter.Release for it) and returns true, or
// returns false when none is waiting; then admission is tried once more.
// The refusal the first try counted (max_connections) is the closed
// connection's.
template <typename CloseLongestWaiting>
ConnectionLimiter::Admission AdmitEvictingLongestWaiting(
    ConnectionLimiter& limiter, std::string_view client_address,
    CloseLongestWaiting close_longest_waiting) {
  const ConnectionLimiter::Admission admission =
      limiter.TryAdmit(client_address);
  if (admission != ConnectionLimiter::Admission::kOverTotal ||
      !close_longest_waiting()) {
    return admission;
  }
  return limiter.TryAdmit(client_address);
}

}  // namespace ik::server

#endif  // IK_SERVER_WAITING_CONNECTIONS_H_
