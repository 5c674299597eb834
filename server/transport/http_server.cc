// The event-driven HTTP server on Boost.Beast; see http_server.h.
#include "server/transport/http_server.h"

#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cmath>
#include <limits>
#include <list>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <unordered_set>
#include <vector>

#include "boost/asio.hpp"
#include "boost/beast/core.hpp"
#include "boost/beast/http.hpp"
#include "server/transport/listen_address.h"
#include "server/transport/waiting_connections.h"

namespace ik::server {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

// After an accept error (out of file descriptors, most likely) the listener
// is retried after this pause instead of spinning.
constexpr std::chrono::milliseconds kAcceptRetryDelay{50};
// A connection closed after its answer has this long to finish sending
// what it was still sending (the rest of a refused body) before the socket
// closes, so that its client reads the answer instead of a reset.
constexpr std::chrono::milliseconds kLingerTime{1000};
// Longest deadline accepted (a year): far beyond any use, well inside the
// clock's range.
constexpr double kMaxTimeoutSeconds = 365.0 * 24 * 3600;

Clock::duration Seconds(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(seconds));
}

// An HTTP Date header value for now ("Wed, 16 Dec 2026 23:10:55 GMT").
std::string HttpDate() {
  const time_t now = time(nullptr);
  tm utc{};
  gmtime_r(&now, &utc);
  char text[64];
  const std::size_t n =
      strftime(text, sizeof text, "%a, %d %b %Y %H:%M:%S GMT", &utc);
  return std::string(text, n);
}

bool IsPeerGone(const beast::error_code& ec) {
  return ec == http::error::end_of_stream ||
         ec == http::error::partial_message || ec == asio::error::eof ||
         ec == asio::error::connection_reset ||
         ec == asio::error::broken_pipe || ec == asio::error::operation_aborted;
}

// Status for a request head the parser refused with `ec`: 505 for an HTTP
// version it cannot read ("HTTP/9.9"), else 400 (syntax, an oversized head,
// a Content-Length that is not one number).
int StatusForBadHead(const beast::error_code& ec) {
  return ec == http::error::bad_version ? 505 : 400;
}

}  // namespace

HttpServerAnswer PlainTextAnswer(int status, std::string body) {
  HttpServerAnswer answer;
  answer.status = status;
  answer.content_type = "text/plain; charset=utf-8";
  answer.body = std::move(body);
  return answer;
}

struct HttpServer::Loop {
  class Connection;

  Loop(Options server_options, Handler request_handler,
       ConnectionMetrics* connection_metrics)
      : options(std::move(server_options)),
        handler(std::move(request_handler)),
        metrics(connection_metrics),
        limiter(options.frontend, options.limits.connections,
                connection_metrics) {}

  // One listening socket per address bound, each with its own retry timer.
  struct Acceptor {
    explicit Acceptor(asio::io_context& io) : socket(io), retry(io) {}
    tcp::acceptor socket;
    asio::steady_timer retry;
  };

  void Accept(Acceptor& acceptor);
  void OnAccepted(tcp::socket socket);
  void RecordClosed(CloseReason reason) {
    if (metrics != nullptr) metrics->RecordClosed(options.frontend, reason);
  }

  // Declared before `io`: connections still queued in `io` when it is
  // destroyed release themselves here.
  const Options options;
  const Handler handler;
  ConnectionMetrics* const metrics;
  ConnectionLimiter limiter;
  // Loop thread only.
  std::unordered_set<Connection*> connections;
  // Admitted connections waiting for a request (its head not complete yet,
  // or idle between keep-alive requests), the longest-waiting first: at the
  // total cap the first one makes room for a new connection.
  std::list<Connection*> waiting;
  std::size_t refusing = 0;
  bool stopped = false;

  asio::io_context io{1};
  std::vector<std::unique_ptr<Acceptor>> acceptors;
  std::thread thread;
};

// One client connection; every member is used on the loop thread only.
// Kept alive by the asynchronous operation (or the handler's Respond) that
// holds a reference to it.
class HttpServer::Loop::Connection
    : public std::enable_shared_from_this<Connection> {
 public:
  Connection(Loop& loop, tcp::socket socket, std::string client, bool admitted)
      : loop_(loop),
        socket_(std::move(socket)),
        timer_(loop.io),
        client_(std::move(client)),
        admitted_(admitted) {}

  ~Connection() {
    if (waiting_at_.has_value()) loop_.waiting.erase(*waiting_at_);
    if (admitted_) {
      ReleaseAdmission();
    } else {
      --loop_.refusing;
    }
  }

  void Start() {
    loop_.connections.insert(this);
    const auto window =
        admitted_ ? Seconds(loop_.options.limits.header_timeout_seconds)
                  : std::chrono::duration_cast<Clock::duration>(kRefusalWindow);
    ReadHead(Clock::now() + window);
  }

  // Closes the socket now (its descriptor and its place under the caps are
  // free at once); the object lives until its pending operations end.
  void Close() {
    if (phase_ == Phase::kClosed) return;
    EnterPhase(Phase::kClosed);
    ++generation_;
    timer_.cancel();
    beast::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
    loop_.connections.erase(this);
    if (admitted_) ReleaseAdmission();
  }

 private:
  enum class Phase {
    kHeader,
    kBody,
    kHandling,
    kWrite,
    kIdle,
    kLinger,
    kClosed
  };

  // Moves to `phase`, keeping Loop::waiting in step: an admitted connection
  // is there, at the back (waiting since now), while it waits for a request.
  void EnterPhase(Phase phase) {
    if (waiting_at_.has_value()) {
      loop_.waiting.erase(*waiting_at_);
      waiting_at_.reset();
    }
    if (admitted_ && (phase == Phase::kHeader || phase == Phase::kIdle)) {
      waiting_at_ = loop_.waiting.insert(loop_.waiting.end(), this);
    }
    phase_ = phase;
  }

  void ReleaseAdmission() {
    if (released_) return;
    released_ = true;
    loop_.limiter.Release(client_);
  }

  // Closes the connection at `deadline` unless the phase moves on first.
  void Arm(Clock::time_point deadline) {
    const std::uint64_t generation = ++generation_;
    timer_.expires_at(deadline);
    timer_.async_wait(
        [self = shared_from_this(), generation](const beast::error_code& ec) {
          if (ec || generation != self->generation_) return;
          self->OnDeadline();
        });
  }

  void OnDeadline() {
    switch (phase_) {
      case Phase::kHeader:
        // A refused connection was already counted at accept.
        if (admitted_) loop_.RecordClosed(CloseReason::kHeaderTimeout);
        break;
      case Phase::kBody:
        loop_.RecordClosed(CloseReason::kBodyTimeout);
        break;
      case Phase::kWrite:
        loop_.RecordClosed(CloseReason::kWriteTimeout);
        break;
      case Phase::kIdle:
        loop_.RecordClosed(CloseReason::kIdleTimeout);
        break;
      case Phase::kHandling:
      case Phase::kLinger:
      case Phase::kClosed:
        break;
    }
    Close();
  }

  void ReadHead(Clock::time_point deadline) {
    EnterPhase(Phase::kHeader);
    Arm(deadline);
    parser_.emplace();
    parser_->header_limit(kMaxHeaderBytes);
    // The body limit depends on the path; it is set once the head is in.
    // (Beast 1.74 compares a length against boost::none as larger, so "no
    // limit" is the largest number.)
    parser_->body_limit(std::numeric_limits<std::uint64_t>::max());
    http::async_read_header(
        socket_, buffer_, *parser_,
        [self = shared_from_this()](const beast::error_code& ec, std::size_t) {
          self->OnHead(ec);
        });
  }

  // Keep-alive: waits for the next request's first byte.
  void WaitForNextRequest() {
    const HttpLimits& limits = loop_.options.limits;
    if (buffer_.size() > 0) {  // pipelined: already here
      ReadHead(Clock::now() + Seconds(limits.header_timeout_seconds));
      return;
    }
    EnterPhase(Phase::kIdle);
    Arm(Clock::now() + Seconds(limits.idle_timeout_seconds));
    socket_.async_wait(
        tcp::socket::wait_read,
        [self = shared_from_this()](const beast::error_code& ec) {
          if (ec || self->phase_ != Phase::kIdle) return;
          self->ReadHead(
              Clock::now() +
              Seconds(self->loop_.options.limits.header_timeout_seconds));
        });
  }

  void OnHead(const beast::error_code& ec) {
    if (phase_ == Phase::kClosed) return;
    if (ec) {
      if (IsPeerGone(ec) || !admitted_) {
        Close();
        return;
      }
      const int status = StatusForBadHead(ec);
      version_ = 11;
      close_after_write_ = true;
      Write(PlainTextAnswer(status,
                            "malformed HTTP request: " + ec.message() + "\n"));
      return;
    }
    const auto& request = parser_->get();
    version_ = request.version();
    is_head_ = request.method() == http::verb::head;
    keep_alive_ = request.keep_alive();
    if (version_ != 10 && version_ != 11) {
      version_ = 11;
      close_after_write_ = true;
      Write(PlainTextAnswer(505, "HTTP version not supported\n"));
      return;
    }
    if (!admitted_) {
      close_after_write_ = true;
      Write(loop_.options.overloaded);
      return;
    }
    request_ = HttpServerRequest{};
    request_.method = std::string(request.method_string());
    const auto target = request.target();
    request_.path = std::string(target.substr(0, target.find('?')));
    const std::size_t limit = loop_.options.body_limit(request_.path);
    if (const auto length = parser_->content_length(); length.has_value()) {
      request_.declared_length = std::to_string(*length);
      if (*length > limit) {
        request_.body_too_large = true;
        close_after_write_ = true;
        Dispatch();
        return;
      }
    }
    if (parser_->is_done()) {
      Dispatch();
      return;
    }
    parser_->body_limit(limit);
    EnterPhase(Phase::kBody);
    Arm(Clock::now() + Seconds(loop_.options.limits.body_timeout_seconds));
    if (beast::iequals(request[http::field::expect], "100-continue")) {
      static constexpr std::string_view kContinue =
          "HTTP/1.1 100 Continue\r\n\r\n";
      asio::async_write(socket_,
                        asio::buffer(kContinue.data(), kContinue.size()),
                        [self = shared_from_this()](
                            const beast::error_code& write_error, std::size_t) {
                          if (self->phase_ != Phase::kBody) return;
                          if (write_error) {
                            self->Close();
                            return;
                          }
                          self->ReadBody();
                        });
      return;
    }
    ReadBody();
  }

  void ReadBody() {
    http::async_read(
        socket_, buffer_, *parser_,
        [self = shared_from_this()](const beast::error_code& ec, std::size_t) {
          self->OnBody(ec);
        });
  }

  void OnBody(const beast::error_code& ec) {
    if (phase_ != Phase::kBody) return;
    if (ec == http::error::body_limit) {
      request_.body_too_large = true;
      close_after_write_ = true;
      Dispatch();
      return;
    }
    if (ec) {
      if (IsPeerGone(ec)) {
        Close();
        return;
      }
      close_after_write_ = true;
      Write(PlainTextAnswer(
          400, "malformed HTTP request body: " + ec.message() + "\n"));
      return;
    }
    request_.body = std::move(parser_->get().body());
    Dispatch();
  }

  void Dispatch() {
    EnterPhase(Phase::kHandling);
    ++generation_;  // no deadline while the handler works
    timer_.cancel();
    parser_.reset();
    Respond respond = [self = shared_from_this()](HttpServerAnswer answer) {
      asio::post(self->loop_.io, [self, answer = std::move(answer)]() mutable {
        if (self->phase_ == Phase::kHandling) self->Write(std::move(answer));
      });
    };
    loop_.handler(std::move(request_), std::move(respond));
  }

  void Write(HttpServerAnswer answer) {
    EnterPhase(Phase::kWrite);
    Arm(Clock::now() + Seconds(loop_.options.limits.write_timeout_seconds));
    response_ = {};
    response_.version(version_);
    response_.result(static_cast<unsigned>(answer.status));
    response_.set(http::field::date, HttpDate());
    response_.set(http::field::content_type, answer.content_type);
    response_.set(http::field::content_length,
                  std::to_string(answer.body.size()));
    for (const auto& [name, value] : answer.headers) response_.set(name, value);
    response_.keep_alive(keep_alive_ && !close_after_write_);
    if (!is_head_) response_.body() = std::move(answer.body);
    http::async_write(
        socket_, response_,
        [self = shared_from_this()](const beast::error_code& ec, std::size_t) {
          self->OnWritten(ec);
        });
  }

  void OnWritten(const beast::error_code& ec) {
    if (phase_ != Phase::kWrite) return;
    if (ec) {
      Close();
      return;
    }
    if (close_after_write_ || !keep_alive_) {
      Linger();
      return;
    }
    WaitForNextRequest();
  }

  // Half-closes and discards what the client still sends, for at most
  // kLingerTime, then closes.
  void Linger() {
    EnterPhase(Phase::kLinger);
    Arm(Clock::now() + kLingerTime);
    beast::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_send, ignored);
    Discard();
  }

  void Discard() {
    socket_.async_read_some(
        asio::buffer(discard_),
        [self = shared_from_this()](const beast::error_code& ec, std::size_t) {
          if (self->phase_ != Phase::kLinger) return;
          if (ec) {
            self->Close();
            return;
          }
          self->Discard();
        });
  }

  Loop& loop_;
  tcp::socket socket_;
  asio::steady_timer timer_;
  const std::string client_;
  const bool admitted_;
  Phase phase_ = Phase::kHeader;
  // Its place in Loop::waiting, while there.
  std::optional<std::list<Connection*>::iterator> waiting_at_;
  bool released_ = false;
  std::uint64_t generation_ = 0;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  HttpServerRequest request_;
  unsigned version_ = 11;
  bool is_head_ = false;
  bool keep_alive_ = false;
  bool close_after_write_ = false;
  http::response<http::string_body> response_;
  std::array<char, 4096> discard_{};
};

void HttpServer::Loop::Accept(Acceptor& acceptor) {
  acceptor.socket.async_accept(
      [this, &acceptor](const beast::error_code& ec, tcp::socket socket) {
        if (stopped || ec == asio::error::operation_aborted) return;
        if (ec) {
          acceptor.retry.expires_after(kAcceptRetryDelay);
          acceptor.retry.async_wait(
              [this, &acceptor](const beast::error_code& wait_ec) {
                if (!wait_ec && !stopped) Accept(acceptor);
              });
          return;
        }
        OnAccepted(std::move(socket));
        Accept(acceptor);
      });
}

void HttpServer::Loop::OnAccepted(tcp::socket socket) {
  beast::error_code ec;
  const tcp::endpoint peer = socket.remote_endpoint(ec);
  if (ec) return;  // already gone
  socket.set_option(tcp::no_delay(true), ec);
  std::string client = peer.address().to_string();
  const ConnectionLimiter::Admission admission =
      AdmitEvictingLongestWaiting(limiter, client, [this] {
        if (waiting.empty()) return false;
        waiting.front()->Close();
        return true;
      });
  const bool admitted = admission == ConnectionLimiter::Admission::kAdmitted;
  if (!admitted && refusing >= kMaxRefusingConnections) return;  // closes
  if (!admitted) ++refusing;
  std::make_shared<Connection>(*this, std::move(socket), std::move(client),
                               admitted)
      ->Start();
}

absl::Status CheckHttpLimits(const std::string& flag_prefix,
                             const HttpLimits& limits) {
  const struct {
    const char* name;
    double seconds;
  } times[] = {{"header-timeout-seconds", limits.header_timeout_seconds},
               {"body-timeout-seconds", limits.body_timeout_seconds},
               {"idle-timeout-seconds", limits.idle_timeout_seconds},
               {"write-timeout-seconds", limits.write_timeout_seconds}};
  for (const auto& t : times) {
    if (!(std::isfinite(t.seconds) && t.seconds > 0 &&
          t.seconds <= kMaxTimeoutSeconds)) {
      std::ostringstream message;
      message << flag_prefix << t.name << " must be > 0 and at most "
              << kMaxTimeoutSeconds << " seconds, got " << t.seconds;
      return absl::InvalidArgumentError(message.str());
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<HttpServer>> HttpServer::Start(
    Options options, Handler handler, ConnectionMetrics* metrics) {
  const std::string listen = options.listen;
  const char* what =
      options.frontend == Frontend::kMetrics ? "metrics" : "HTTP";
  const auto unavailable = [&listen, what](const std::string& reason) {
    return absl::UnavailableError(std::string("cannot serve ") + what + " on " +
                                  listen + ": " + reason);
  };
  const absl::StatusOr<ListenAddress> address = ParseListenAddress(listen);
  if (!address.ok())
    return unavailable(std::string(address.status().message()));
  absl::StatusOr<BoundSockets> bound =
      BindListenAddress(*address, asio::socket_base::max_listen_connections);
  if (!bound.ok()) return unavailable(std::string(bound.status().message()));
  std::unique_ptr<HttpServer> created(new HttpServer());
  created->loop_ =
      std::make_unique<Loop>(std::move(options), std::move(handler), metrics);
  Loop& loop = *created->loop_;
  beast::error_code ec;
  for (std::size_t i = 0; i < bound->fds.size(); ++i) {
    const int fd = bound->fds[i];
    sockaddr_storage local{};
    socklen_t length = sizeof local;
    getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length);
    auto acceptor = std::make_unique<Loop::Acceptor>(loop.io);
    acceptor->socket.assign(local.ss_family == AF_INET6 ? tcp::v6() : tcp::v4(),
                            fd, ec);
    if (ec) {
      // The acceptors made so far own theirs; close the rest.
      for (std::size_t j = i; j < bound->fds.size(); ++j) {
        close(bound->fds[j]);
      }
      return unavailable(ec.message());
    }
    loop.acceptors.push_back(std::move(acceptor));
  }
  created->address_ =
      ListenHostAsWritten(listen) + ":" + std::to_string(bound->port);
  for (const auto& acceptor : loop.acceptors) loop.Accept(*acceptor);
  loop.thread = std::thread([&loop] { loop.io.run(); });
  return created;
}

HttpServer::~HttpServer() { Stop(); }

void HttpServer::Stop() {
  if (loop_ == nullptr || !loop_->thread.joinable()) return;
  Loop* loop = loop_.get();
  asio::post(loop->io, [loop] {
    loop->stopped = true;
    beast::error_code ignored;
    for (const auto& acceptor : loop->acceptors) {
      acceptor->socket.close(ignored);
      acceptor->retry.cancel();
    }
    const auto open = loop->connections;
    for (Loop::Connection* connection : open) connection->Close();
  });
  loop->thread.join();
}

}  // namespace ik::server
