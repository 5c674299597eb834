// ikd's plaintext gRPC accept loop; see grpc_listener.h.
#include "server/transport/grpc_listener.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/tcp.h>  // tcp_info with tcpi_bytes_received
#include <malloc.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <list>
#include <mutex>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "grpc/support/log.h"
#include "grpcpp/server_posix.h"

namespace ik::server {
namespace {

using Clock = std::chrono::steady_clock;

// The client connection preface (RFC 9113 section 3.4), then a 9-byte frame
// header whose type (4th byte) must be SETTINGS.
constexpr std::string_view kPreface = "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n";
constexpr std::size_t kFrameHeaderBytes = 9;
constexpr std::size_t kHandshakeBytes = kPreface.size() + kFrameHeaderBytes;

constexpr int kListenBacklog = 1024;
constexpr int kMaxEvents = 64;
// How often handed-off descriptors are checked (see grpc_listener.h).
constexpr std::chrono::milliseconds kHandedOffCheckInterval{1000};
// At most one malloc_trim per this while over the memory bound.
constexpr std::chrono::milliseconds kTrimInterval{1000};

std::string ErrnoText(int error) { return std::strerror(error); }

// Whether accept4's `error` concerns only the connection being accepted, so
// the next accept may succeed: those accept(2) says to treat like EAGAIN
// (network errors already pending on the new socket), ECONNABORTED (the
// client left first) and EPERM (a firewall rule refused it).
bool ConcernsOneConnection(int error) {
  switch (error) {
    case EINTR:
    case ECONNABORTED:
    case EPERM:
    case EPROTO:
    case ENETDOWN:
    case ENOPROTOOPT:
    case EHOSTDOWN:
    case ENONET:
    case EHOSTUNREACH:
    case EOPNOTSUPP:
    case ENETUNREACH:
    case ETIMEDOUT:
      return true;
    default:
      return false;
  }
}

std::mutex accept_failure_mutex;
std::function<void()>* accept_failure_handler = nullptr;
std::atomic<bool> accept_failure_reported{false};

// Runs the handler of WatchAcceptFailures, once per process.
void ReportAcceptFailure() {
  if (accept_failure_reported.exchange(true)) return;
  std::lock_guard<std::mutex> lock(accept_failure_mutex);
  if (accept_failure_handler != nullptr) (*accept_failure_handler)();
}

// "1.2.3.4" or "::1" (an IPv4-mapped IPv6 address as IPv4).
std::string PeerIp(const sockaddr_storage& address) {
  char text[INET6_ADDRSTRLEN] = {};
  if (address.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&address);
    inet_ntop(AF_INET, &v4->sin_addr, text, sizeof text);
  } else if (address.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&address);
    if (IN6_IS_ADDR_V4MAPPED(&v6->sin6_addr)) {
      inet_ntop(AF_INET, &v6->sin6_addr.s6_addr[12], text, sizeof text);
    } else {
      inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof text);
    }
  }
  return text;
}

// Splits "host:port" / "[v6]:port"; false when there is no port.
bool SplitHostPort(const std::string& address, std::string* host,
                   std::string* port) {
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos) return false;
  *host = address.substr(0, colon);
  *port = address.substr(colon + 1);
  if (host->size() >= 2 && host->front() == '[' && host->back() == ']') {
    *host = host->substr(1, host->size() - 2);
  }
  return !port->empty();
}

// Bytes the kernel has received on socket `fd` so far, 0 when unknown.
std::uint64_t BytesReceived(int fd) {
  tcp_info info{};
  socklen_t length = sizeof info;
  if (getsockopt(fd, IPPROTO_TCP, TCP_INFO, &info, &length) != 0) return 0;
  return info.tcpi_bytes_received;
}

// This process's resident set, in bytes (/proc/self/statm), 0 when unknown.
std::size_t ResidentBytes() {
  std::FILE* statm = std::fopen("/proc/self/statm", "r");
  if (statm == nullptr) return 0;
  unsigned long pages = 0, resident = 0;
  const int read = std::fscanf(statm, "%lu %lu", &pages, &resident);
  std::fclose(statm);
  return read == 2 ? resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE))
                   : 0;
}

// The socket inode `fd` names, 0 when it names nothing.
ino_t InodeOf(int fd) {
  struct stat st {};
  return fstat(fd, &st) == 0 ? st.st_ino : 0;
}

}  // namespace

// One connection ikd admitted: in its handshake (fd is ikd's), or handed off
// (fd is gRPC's, watch_fd ikd's duplicate).
struct Connection {
  int fd = -1;
  int watch_fd = -1;
  ino_t inode = 0;
  std::string peer_ip;
  Clock::time_point deadline;
  bool handed_off = false;
  bool shed = false;
  // Its place in Loop::handshaking while not handed off.
  std::list<Connection*>::iterator in_handshake;
  // tcpi_bytes_received at the memory guard's previous look.
  std::uint64_t bytes_received = 0;
};

struct GrpcListener::Loop {
  int epoll_fd = -1;
  int wake_fd = -1;
  int reserve_fd = -1;
  std::vector<int> listen_fds;
  std::atomic<bool> stopping{false};
  grpc::Server* server = nullptr;
  std::unordered_map<Connection*, std::unique_ptr<Connection>> connections;
  // Connections in their handshake, oldest first (so also by deadline).
  std::list<Connection*> handshaking;
  Clock::time_point accept_paused_until{};
  bool accept_paused = false;
  Clock::time_point next_check{};
  Clock::time_point next_memory_check{};
  Clock::time_point next_trim{};
  // Whether the memory guard's previous look took per-connection baselines.
  bool memory_watched = false;

  ~Loop() {
    for (auto& [key, c] : connections) {
      if (!c->handed_off && c->fd >= 0) close(c->fd);
      if (c->watch_fd >= 0) close(c->watch_fd);
    }
    for (int fd : listen_fds) close(fd);
    if (reserve_fd >= 0) close(reserve_fd);
    if (wake_fd >= 0) close(wake_fd);
    if (epoll_fd >= 0) close(epoll_fd);
  }
};

GrpcListener::GrpcListener(const Options& options, ConnectionMetrics* metrics)
    : options_(options),
      limiter_(Frontend::kGrpc, options.limits, metrics),
      metrics_(metrics),
      loop_(std::make_unique<Loop>()) {}

GrpcListener::~GrpcListener() { Stop(); }

absl::StatusOr<std::unique_ptr<GrpcListener>> GrpcListener::Bind(
    const Options& options, ConnectionMetrics* metrics) {
  const auto fail = [&options](const std::string& why) {
    return absl::UnavailableError("cannot listen for gRPC on " +
                                  options.listen + " (" + why + ")");
  };
  std::string host, port;
  if (!SplitHostPort(options.listen, &host, &port)) {
    return fail("expected host:port");
  }
  const bool wildcard = host.empty() || host == "0.0.0.0" || host == "::";
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  hints.ai_family = wildcard ? AF_INET6 : AF_UNSPEC;
  addrinfo* found = nullptr;
  const int gai = getaddrinfo(wildcard ? nullptr : host.c_str(), port.c_str(),
                              &hints, &found);
  if (gai != 0 && wildcard) {
    // No IPv6 on this host: every IPv4 address instead.
    hints.ai_family = AF_INET;
    if (getaddrinfo(nullptr, port.c_str(), &hints, &found) != 0) {
      return fail(gai_strerror(gai));
    }
  } else if (gai != 0) {
    return fail(gai_strerror(gai));
  }
  std::unique_ptr<GrpcListener> made(new GrpcListener(options, metrics));
  Loop& loop = *made->loop_;
  int bound_port = 0;
  std::string error;
  for (addrinfo* ai = found; ai != nullptr; ai = ai->ai_next) {
    const int fd =
        socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
               ai->ai_protocol);
    if (fd < 0) {
      error = ErrnoText(errno);
      continue;
    }
    const int one = 1, zero = 0;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (ai->ai_family == AF_INET6 && wildcard) {
      setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &zero, sizeof zero);
    }
    // Every address of the host on the same port: the first one's, when 0
    // was asked.
    if (bound_port != 0) {
      if (ai->ai_family == AF_INET) {
        reinterpret_cast<sockaddr_in*>(ai->ai_addr)->sin_port =
            htons(static_cast<std::uint16_t>(bound_port));
      } else if (ai->ai_family == AF_INET6) {
        reinterpret_cast<sockaddr_in6*>(ai->ai_addr)->sin6_port =
            htons(static_cast<std::uint16_t>(bound_port));
      }
    }
    if (bind(fd, ai->ai_addr, ai->ai_addrlen) != 0 ||
        listen(fd, kListenBacklog) != 0) {
      error = ErrnoText(errno);
      close(fd);
      freeaddrinfo(found);
      return fail(error);
    }
    sockaddr_storage local{};
    socklen_t length = sizeof local;
    getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length);
    bound_port =
        ntohs(local.ss_family == AF_INET
                  ? reinterpret_cast<sockaddr_in*>(&local)->sin_port
                  : reinterpret_cast<sockaddr_in6*>(&local)->sin6_port);
    loop.listen_fds.push_back(fd);
  }
  freeaddrinfo(found);
  if (loop.listen_fds.empty())
    return fail(error.empty() ? "no address" : error);
  made->port_ = bound_port;

  loop.epoll_fd = epoll_create1(EPOLL_CLOEXEC);
  loop.wake_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  loop.reserve_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (loop.epoll_fd < 0 || loop.wake_fd < 0) return fail(ErrnoText(errno));
  epoll_event wake{};
  wake.events = EPOLLIN;
  wake.data.ptr = nullptr;
  epoll_ctl(loop.epoll_fd, EPOLL_CTL_ADD, loop.wake_fd, &wake);
  return made;
}

namespace {

// Tags of the epoll set's non-connection entries (connections use their
// Connection*): data.u64 values below 4096 are never valid pointers.
constexpr std::uint64_t kWakeTag = 0;
constexpr std::uint64_t kListenTagBase = 1;  // + index into listen_fds

}  // namespace

void GrpcListener::Start(grpc::Server* server) {
  Loop& loop = *loop_;
  loop.server = server;
  for (std::size_t i = 0; i < loop.listen_fds.size(); ++i) {
    epoll_event event{};
    event.events = EPOLLIN;
    event.data.u64 = kListenTagBase + i;
    epoll_ctl(loop.epoll_fd, EPOLL_CTL_ADD, loop.listen_fds[i], &event);
  }
  thread_ = std::thread([this] {
    Loop& loop = *loop_;
    const auto set_listening = [&loop](bool on) {
      for (std::size_t i = 0; i < loop.listen_fds.size(); ++i) {
        epoll_event event{};
        event.events = on ? static_cast<std::uint32_t>(EPOLLIN) : 0u;
        event.data.u64 = kListenTagBase + i;
        epoll_ctl(loop.epoll_fd, EPOLL_CTL_MOD, loop.listen_fds[i], &event);
      }
    };
    // Looks at what each handed-off connection received since the previous
    // look; with `shed`, aborts those that received kMinShedBytes or more
    // (gRPC then closes them; their watches report them released). The
    // first look after a calm spell only takes the baseline.
    const auto look_at_connections = [this, &loop](bool shed) {
      for (const auto& [key, c] : loop.connections) {
        if (!c->handed_off || c->shed) continue;
        const std::uint64_t now_received = BytesReceived(c->watch_fd);
        const std::uint64_t received = now_received - c->bytes_received;
        c->bytes_received = now_received;
        if (!shed || !loop.memory_watched || received < kMinShedBytes) {
          continue;
        }
        c->shed = true;
        // A TCP disconnect: resets the peer and drops the bytes gRPC has
        // not read yet; gRPC's next read fails and it closes its descriptor.
        sockaddr unspecified{};
        unspecified.sa_family = AF_UNSPEC;
        connect(c->watch_fd, &unspecified, sizeof unspecified);
        if (metrics_ != nullptr) {
          metrics_->RecordClosed(Frontend::kGrpc, CloseReason::kMemoryPressure);
        }
      }
      loop.memory_watched = true;
    };
    const auto release = [this, &loop](Connection* c, bool timed_out) {
      if (c->handed_off) {
        close(c->watch_fd);  // drops the epoll registration too
      } else {
        close(c->fd);
        loop.handshaking.erase(c->in_handshake);
      }
      if (timed_out && metrics_ != nullptr) {
        metrics_->RecordClosed(Frontend::kGrpc, CloseReason::kHandshakeTimeout);
      }
      limiter_.Release(c->peer_ip);
      loop.connections.erase(c);
    };
    const auto hand_off = [&loop, &release](Connection* c) {
      epoll_ctl(loop.epoll_fd, EPOLL_CTL_DEL, c->fd, nullptr);
      c->watch_fd = fcntl(c->fd, F_DUPFD_CLOEXEC, 0);
      if (c->watch_fd < 0) {  // no descriptor to watch it with: refuse it
        release(c, false);
        return;
      }
      c->inode = InodeOf(c->fd);
      c->handed_off = true;
      loop.handshaking.erase(c->in_handshake);
      epoll_event event{};
      event.events = EPOLLRDHUP;  // EPOLLHUP and EPOLLERR always
      event.data.ptr = c;
      epoll_ctl(loop.epoll_fd, EPOLL_CTL_ADD, c->watch_fd, &event);
      grpc::AddInsecureChannelFromFd(loop.server, c->fd);
    };
    // Hands `c` over once its preface and first frame header are there, or
    // as soon as its bytes cannot be HTTP/2 (gRPC answers those itself);
    // closes it when the client has gone.
    const auto check_handshake = [&hand_off, &release](Connection* c) {
      std::array<unsigned char, kHandshakeBytes> head{};
      const ssize_t n = recv(c->fd, head.data(), head.size(), MSG_PEEK);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
        release(c, false);
        return;
      }
      if (n < 0) return;
      const auto got = static_cast<std::size_t>(n);
      const std::size_t preface_part = std::min(got, kPreface.size());
      const bool preface_ok =
          std::memcmp(head.data(), kPreface.data(), preface_part) == 0;
      // A first frame other than SETTINGS goes to gRPC too, which answers
      // the protocol error itself.
      if (!preface_ok || got == kHandshakeBytes) hand_off(c);
    };
    enum class Accepted { kMore, kDrained, kPause, kBroken };
    int broken_error = 0;  // accept4's errno when it returned kBroken
    const auto accept_one = [this, &loop, &check_handshake, &release,
                             &broken_error](int listen_fd) -> Accepted {
      sockaddr_storage peer{};
      socklen_t length = sizeof peer;
      const int fd = accept4(listen_fd, reinterpret_cast<sockaddr*>(&peer),
                             &length, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        const int error = errno;
        if (error == EMFILE || error == ENFILE) {
          // Refuse the waiting connection with the reserve descriptor, so
          // the backlog keeps draining (clients see a reset, not a hang).
          if (loop.reserve_fd >= 0) {
            close(loop.reserve_fd);
            const int refused = accept4(listen_fd, nullptr, nullptr,
                                        SOCK_NONBLOCK | SOCK_CLOEXEC);
            if (refused >= 0) {
              close(refused);
              if (metrics_ != nullptr) {
                metrics_->RecordClosed(Frontend::kGrpc,
                                       CloseReason::kMaxConnections);
              }
            }
            loop.reserve_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
            if (refused >= 0) return Accepted::kMore;
          }
          return Accepted::kPause;
        }
        if (error == ENOBUFS || error == ENOMEM) return Accepted::kPause;
        if (error == EAGAIN) return Accepted::kDrained;
        if (ConcernsOneConnection(error)) return Accepted::kMore;
        // The listening socket itself is broken (EBADF, EINVAL after a
        // shutdown, ENOTSOCK ...): it will never accept again.
        broken_error = error;
        return Accepted::kBroken;
      }
      const std::string ip = PeerIp(peer);
      ConnectionLimiter::Admission admission = limiter_.TryAdmit(ip);
      if (admission == ConnectionLimiter::Admission::kOverTotal &&
          !loop.handshaking.empty()) {
        // Full: the oldest connection still in its handshake makes room (the
        // refusal just counted is its), so connections that never finish
        // one cannot lock out clients that do.
        release(loop.handshaking.front(), false);
        admission = limiter_.TryAdmit(ip);
      }
      if (admission != ConnectionLimiter::Admission::kAdmitted) {
        close(fd);  // counted by the limiter
        return Accepted::kMore;
      }
      const int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      auto owned = std::make_unique<Connection>();
      Connection* c = owned.get();
      c->fd = fd;
      c->peer_ip = ip;
      c->deadline = Clock::now() + options_.handshake_timeout;
      c->in_handshake = loop.handshaking.insert(loop.handshaking.end(), c);
      loop.connections.emplace(c, std::move(owned));
      epoll_event event{};
      event.events = EPOLLIN | EPOLLRDHUP | EPOLLET;
      event.data.ptr = c;
      epoll_ctl(loop.epoll_fd, EPOLL_CTL_ADD, fd, &event);
      check_handshake(c);  // bytes may be there already
      return Accepted::kMore;
    };

    std::array<epoll_event, kMaxEvents> events{};
    loop.next_check = Clock::now() + kHandedOffCheckInterval;
    while (!loop.stopping.load(std::memory_order_acquire)) {
      // Sleep until the next event, handshake deadline, pause end or check.
      Clock::time_point wake_at = loop.next_check;
      if (options_.shed_above_rss_bytes > 0) {
        wake_at = std::min(wake_at, loop.next_memory_check);
      }
      if (loop.accept_paused)
        wake_at = std::min(wake_at, loop.accept_paused_until);
      if (!loop.handshaking.empty()) {
        wake_at = std::min(wake_at, loop.handshaking.front()->deadline);
      }
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(
          wake_at - Clock::now());
      const int timeout_ms =
          static_cast<int>(std::clamp<long long>(wait.count() + 1, 0, 1000));
      const int n =
          epoll_wait(loop.epoll_fd, events.data(), kMaxEvents, timeout_ms);
      for (int i = 0; i < n; ++i) {
        const std::uint64_t tag = events[i].data.u64;
        if (tag == kWakeTag) continue;
        if (tag < kListenTagBase + loop.listen_fds.size()) {
          const int listen_fd = loop.listen_fds[tag - kListenTagBase];
          // A bounded batch, so handshakes and closes are not starved.
          for (int k = 0; k < kMaxEvents; ++k) {
            const Accepted accepted = accept_one(listen_fd);
            if (accepted == Accepted::kDrained) break;
            if (accepted == Accepted::kBroken) {
              // Logged like gRPC's own "Failed accept4" line.
              std::fprintf(stderr, "E grpc_listener] accept on port %d: %s\n",
                           port_, ErrnoText(broken_error).c_str());
              epoll_ctl(loop.epoll_fd, EPOLL_CTL_DEL, listen_fd, nullptr);
              ReportAcceptFailure();
              break;
            }
            if (accepted == Accepted::kPause) {
              loop.accept_paused = true;
              loop.accept_paused_until = Clock::now() + kAcceptBackoff;
              set_listening(false);
              break;
            }
          }
          continue;
        }
        auto* c = static_cast<Connection*>(events[i].data.ptr);
        if (loop.connections.count(c) == 0) continue;  // gone this round
        if (c->handed_off) {
          release(c, false);  // shut down by gRPC, or closed by the peer
        } else {
          check_handshake(c);
        }
      }
      const auto now = Clock::now();
      if (loop.accept_paused && now >= loop.accept_paused_until) {
        loop.accept_paused = false;
        set_listening(true);
      }
      while (!loop.handshaking.empty() &&
             now >= loop.handshaking.front()->deadline) {
        release(loop.handshaking.front(), true);
      }
      if (options_.shed_above_rss_bytes > 0 && now >= loop.next_memory_check) {
        loop.next_memory_check = now + kMemoryCheckInterval;
        const std::size_t resident = ResidentBytes();
        if (resident > options_.shed_above_rss_bytes / 4 * 3) {
          const bool over = resident > options_.shed_above_rss_bytes;
          look_at_connections(over);
          // glibc keeps freed heap for reuse; hand it back while over (not
          // more often: a trim holds the allocator's locks).
          if (over && now >= loop.next_trim) {
            loop.next_trim = now + kTrimInterval;
            malloc_trim(0);
          }
        } else {
          loop.memory_watched = false;
        }
      }
      if (now >= loop.next_check) {
        loop.next_check = now + kHandedOffCheckInterval;
        std::vector<Connection*> closed;
        for (const auto& [key, c] : loop.connections) {
          if (c->handed_off && InodeOf(c->fd) != c->inode) {
            closed.push_back(c.get());
          }
        }
        for (Connection* c : closed) release(c, false);
      }
    }
  });
}

void GrpcListener::Stop() {
  if (!thread_.joinable()) return;
  loop_->stopping.store(true, std::memory_order_release);
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = write(loop_->wake_fd, &one, sizeof one);
  thread_.join();
  // Release what is left so ik_connections{frontend="grpc"} ends at 0.
  for (auto& [key, c] : loop_->connections) limiter_.Release(c->peer_ip);
  loop_.reset();
}

namespace {

// gRPC's default log line, then the accept-failure check.
void LogAndWatch(gpr_log_func_args* args) {
  const char* file = std::strrchr(args->file, '/');
  std::fprintf(
      stderr, "%s %s:%d] %s\n", gpr_log_severity_string(args->severity),
      file != nullptr ? file + 1 : args->file, args->line, args->message);
  if (std::strncmp(args->message, "Failed accept4", 14) != 0) return;
  ReportAcceptFailure();
}

}  // namespace

void WatchAcceptFailures(std::function<void()> on_failure) {
  {
    std::lock_guard<std::mutex> lock(accept_failure_mutex);
    delete accept_failure_handler;
    accept_failure_handler = new std::function<void()>(std::move(on_failure));
  }
  gpr_set_log_function(&LogAndWatch);
}

}  // namespace ik::server
