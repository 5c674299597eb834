// An event-driven HTTP/1.1 server (Boost.Beast on one Asio event-loop
// thread) for ikd's HTTP/JSON gateway and its /metrics endpoint: a few
// threads serve any number of connections, and every connection lives under
// a deadline, so slow or idle clients cannot starve the port.
//
// Per connection, in order (each deadline is absolute, not reset by
// progress, so a client trickling one byte every few seconds is still cut
// off):
//   1. request line and headers: complete within header_timeout of the
//      accept, or on a keep-alive connection of the next request's first
//      byte;                                      else closed: header_timeout
//   2. the body: complete within body_timeout of the end of the headers;
//                                                 else closed: body_timeout
//   3. the handler runs (no deadline: the owner bounds its work);
//   4. the answer: written within write_timeout; else closed: write_timeout
//   5. keep-alive: the next request's first byte within idle_timeout of the
//      answer;                                    else closed: idle_timeout
// Caps (ConnectionLimiter): at max_connections, the open connection that has
// waited longest for a request (its first head not complete, or idle between
// keep-alive requests) is closed to make room, counted as max_connections, so
// connections that never send a request cannot lock out clients that do.
// A connection over max_connections_per_client, or over max_connections with
// every open one busy with a request, is closed at once, except that up to
// kMaxRefusingConnections of them at a time get kRefusalWindow to send their
// request head and are answered 503 with `Connection: close`. Every close
// ikd makes is counted in ik_connections_closed_total{frontend,reason};
// ik_connections{frontend} counts the admitted connections open.
//
// Malformed requests are answered by the server itself and the connection
// closed: 400 (syntax, a head over kMaxHeaderBytes, a Content-Length that is
// not one number), 505 (an HTTP version other than 1.0 and 1.1); a
// declared or chunked body over the handler's limit reaches the handler
// flagged body_too_large (it answers 413) and the connection is closed.
#ifndef IK_SERVER_HTTP_SERVER_H_
#define IK_SERVER_HTTP_SERVER_H_

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/transport/connection_limiter.h"

namespace ik::server {

// Deadlines and caps of one HTTP port. Times in seconds, each > 0.
struct HttpLimits {
  // Total and per-client-address caps on open connections; 0 = no cap.
  ConnectionLimits connections;
  // Request line and headers, from the accept (or the first byte of a later
  // request on the connection).
  double header_timeout_seconds = 10.0;
  // The request body, from the end of its headers.
  double body_timeout_seconds = 60.0;
  // A keep-alive connection waiting for its next request.
  double idle_timeout_seconds = 15.0;
  // Writing one answer (a client that does not read it).
  double write_timeout_seconds = 60.0;
};

// OK when every time in `limits` is finite and > 0 (and fits a deadline),
// else INVALID_ARGUMENT naming the flag: `flag_prefix` + "header-timeout"
// etc. ("--http-header-timeout-seconds must be > 0 seconds, got 0").
absl::Status CheckHttpLimits(const std::string& flag_prefix,
                             const HttpLimits& limits);

// Over-cap connections given the chance to be answered 503 at once; past
// this many the rest are closed without an answer.
inline constexpr std::size_t kMaxRefusingConnections = 16;
// How long such a connection may take to send its request head.
inline constexpr std::chrono::milliseconds kRefusalWindow{1000};
// Request line plus headers, in bytes; larger heads get 400.
inline constexpr std::size_t kMaxHeaderBytes = 16 * 1024;

struct HttpServerRequest {
  std::string method;  // "GET", "POST", ...
  std::string path;    // the target without its query ("/v1/solve")
  std::string body;
  // The body is over body_limit (declared or as sent); `body` is empty and
  // the connection closes after the answer.
  bool body_too_large = false;
  // The declared Content-Length as sent ("123"), empty when chunked.
  std::string declared_length;
};

struct HttpServerAnswer {
  int status = 200;
  std::string content_type;
  std::string body;
  // Extra header fields (e.g. {"Allow", "POST"}).
  std::vector<std::pair<std::string, std::string>> headers;
};

// A text/plain (UTF-8) answer: the server's own errors, /metrics' refusals.
HttpServerAnswer PlainTextAnswer(int status, std::string body);

class HttpServer {
 public:
  // Hands the answer back; callable once, from any thread.
  using Respond = std::function<void(HttpServerAnswer)>;
  // Runs on the event loop with a complete request: must return quickly
  // (hand longer work to a pool) and call `respond` exactly once, now or
  // later.
  using Handler = std::function<void(HttpServerRequest, Respond)>;

  struct Options {
    // "host:port" (IPv6 hosts in brackets); port 0 picks a free port.
    std::string listen;
    Frontend frontend = Frontend::kHttp;
    HttpLimits limits;
    // Largest body accepted for `path`, in bytes.
    std::function<std::size_t(std::string_view path)> body_limit;
    // Answered (with `Connection: close`) to a connection over a cap.
    HttpServerAnswer overloaded;
  };

  // Binds and starts the event loop. Borrows `metrics` (may be null), which
  // must outlive the server. On failure (address in use or invalid) returns
  // UNAVAILABLE "cannot serve HTTP on <listen>: <reason>" ("metrics" for
  // Frontend::kMetrics).
  static absl::StatusOr<std::unique_ptr<HttpServer>> Start(
      Options options, Handler handler, ConnectionMetrics* metrics);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // "host:port" actually bound.
  const std::string& address() const { return address_; }

  // Closes the listener and every connection and joins the event loop. An
  // answer handed to `respond` afterwards is dropped. Idempotent.
  void Stop();

 private:
  struct Loop;
  HttpServer() = default;

  std::unique_ptr<Loop> loop_;
  std::string address_;
};

}  // namespace ik::server

#endif  // IK_SERVER_HTTP_SERVER_H_
