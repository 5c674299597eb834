// ikd's own listening socket and accept loop for plaintext gRPC.
//
// gRPC 1.51's TCP server stops accepting for good after one accept4 error
// such as EMFILE (CVE-2023-4785, fixed upstream after 1.53), and it has no
// connection caps. So for plaintext ikd binds the port itself (every address
// of the host, listen_address.h), accepts on one thread, applies the caps
// (ConnectionLimiter, frontend "grpc"; when the total is reached, the oldest
// connection still in its handshake is closed to make room:
// waiting_connections.h), waits for
// each connection's HTTP/2 preface and first frame header, then hands the
// socket to gRPC (grpc::AddInsecureChannelFromFd), which serves it with the
// server's channel arguments and resource quota.
//
// Running out of resources never stops the loop: on EMFILE/ENFILE a reserve
// descriptor is released to accept and close the waiting connection (counted
// as max_connections); on ENOBUFS/ENOMEM accepting pauses kAcceptBackoff;
// errors that concern one connection (ECONNABORTED, EPERM, the network
// errors accept(2) lists) skip it. Any other error means the listening
// socket itself is broken (EBADF, EINVAL, ENOTSOCK): the listener logs it,
// stops watching that socket (rather than spin on it) and reports it
// (ReportAcceptFailure, accept_failure_watch.h), so that ikd can exit for a
// restart.
//
// gRPC closes a handed-off socket without telling ikd, so the listener keeps a
// duplicate descriptor of each one in its epoll set: gRPC shuts the socket
// down (shutdown(SHUT_RDWR)) before closing it, and a peer's close is seen
// too (EPOLLHUP / EPOLLRDHUP). As a backstop, once a second every handed-off
// descriptor number is checked to still name the same socket (fstat inode);
// once it does not, gRPC has closed it. Either way the duplicate is closed
// and the connection released.
//
// Memory guard: gRPC 1.51 queues every stream a client opens until a handler
// takes it, reset or not, and that queue is neither bounded nor charged
// against refusals of the resource quota (CVE-2023-44487, rapid reset). So
// while ikd's resident memory is above Options::shed_above_rss_bytes, the
// listener shuts down, every kMemoryCheckInterval, the handed-off connections
// that received kMinShedBytes or more since the previous check, the busiest
// first (reason memory_pressure; MemoryGuard in memory_guard.h decides), and
// returns freed heap to the system.
//
// TLS: AddInsecureChannelFromFd takes plaintext only, so with --tls-cert gRPC
// keeps its own listener: no caps, and WatchAcceptFailures
// (accept_failure_watch.h) is the last line.
#ifndef IK_SERVER_GRPC_LISTENER_H_
#define IK_SERVER_GRPC_LISTENER_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "grpcpp/grpcpp.h"
#include "server/transport/connection_limiter.h"
#include "server/transport/memory_guard.h"

namespace ik::server {

// How long accepting pauses after ENOBUFS/ENOMEM (or when no descriptor is
// left even to refuse a connection).
inline constexpr std::chrono::milliseconds kAcceptBackoff{100};
// How often the memory guard looks at ikd's resident memory.
inline constexpr std::chrono::milliseconds kMemoryCheckInterval{20};

class GrpcListener {
 public:
  struct Options {
    // "host:port" as for --listen; port 0 picks a free port. A host that
    // resolves to several addresses ("localhost") is bound on each; an
    // empty host, "0.0.0.0" and "[::]" mean every address.
    std::string listen;
    ConnectionLimits limits;
    // A connection must send the 24-byte HTTP/2 preface and its first frame
    // header (SETTINGS) within this, else it is closed (reason
    // handshake_timeout).
    std::chrono::milliseconds handshake_timeout{10'000};
    // Resident bytes above which the memory guard sheds connections; 0 =
    // no guard.
    std::size_t shed_above_rss_bytes = 0;
  };

  // Binds and listens (no accepting yet). UNAVAILABLE naming the address and
  // the error when the address is taken or invalid. `metrics` (may be null)
  // must outlive the listener.
  static absl::StatusOr<std::unique_ptr<GrpcListener>> Bind(
      const Options& options, ConnectionMetrics* metrics);
  ~GrpcListener();
  GrpcListener(const GrpcListener&) = delete;
  GrpcListener& operator=(const GrpcListener&) = delete;

  // The port bound (resolved when 0 was asked).
  int port() const { return port_; }

  // Starts accepting and handing connections to `server`, which must stay
  // alive until Stop() returns.
  void Start(grpc::Server* server);

  // Stops accepting, closes the listening sockets and connections still in
  // their handshake, and forgets handed-off ones (gRPC closes those at its
  // Shutdown). Idempotent; call before shutting `server` down.
  void Stop();

 private:
  class Loop;
  GrpcListener(const Options& options, ConnectionMetrics* metrics);

  const Options options_;
  ConnectionLimiter limiter_;
  ConnectionMetrics* const metrics_;
  int port_ = 0;
  std::unique_ptr<Loop> loop_;
  std::thread thread_;
};

}  // namespace ik::server

#endif  // IK_SERVER_GRPC_LISTENER_H_
