// ikd's plaintext gRPC accept loop; see grpc_listener.h.
#include "server/transport/grpc_listener.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/tcp.h>  // tcp_info with tcpi_bytes_received
#include <malloc.h>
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
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <list>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"
#include "grpcpp/server_posix.h"
#include "server/transport/accept_failure_watch.h"
#include "server/transport/listen_address.h"
#include "server/transport/memory_guard.h"
#include "server/transport/waiting_connections.h"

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

// Tags of the epoll set's non-connection entries (connections use their
// Connection*): data.u64 values below 4096 are never valid pointers.
constexpr std::uint64_t kWakeTag = 0;
constexpr std::uint64_t kListenTagBase = 1;  // + index into listen_fds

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
  // Its place in Loop::handshaking_ while not handed off.
  std::list<Connection*>::iterator in_handshake;
};

namespace {

// The memory guard's name for `c` (memory_guard.h): its address.
std::uint64_t GuardId(const Connection* c) {
  return static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(c));
}

}  // namespace

// The accept loop's state and its steps; every method but Wake runs on the
// listener's thread once Start has been called.
class GrpcListener::Loop {
 public:
  Loop(const Options& options, ConnectionLimiter& limiter,
       ConnectionMetrics* metrics)
      : options_(options),
        limiter_(limiter),
        metrics_(metrics),
        memory_guard_(options.shed_above_rss_bytes) {}
  ~Loop();
  Loop(const Loop&) = delete;
  Loop& operator=(const Loop&) = delete;

  // Takes the bound sockets and makes the epoll set; the reason on failure.
  absl::Status Open(std::vector<int> listen_fds, int port);
  // Puts the listening sockets in the epoll set, for `server`.
  void Register(grpc::Server* server);
  // Accepts and serves until Wake.
  void Run();
  // Ends Run; any thread.
  void Wake();
  // Releases every connection still counted, so ik_connections ends at 0.
  void ReleaseAll();

 private:
  enum class Accepted { kMore, kDrained, kPause, kBroken };

  int WaitMilliseconds() const;
  void OnListenReady(int listen_fd);
  void OnConnectionEvent(Connection* c);
  // One accept4 on `listen_fd`, and what the loop does next.
  Accepted AcceptOne(int listen_fd);
  // EMFILE/ENFILE: accepts and closes the waiting connection with the
  // reserve descriptor, so the backlog keeps draining (clients see a reset,
  // not a hang).
  Accepted RefuseWithReserve(int listen_fd);
  // Admits the accepted socket `fd` (the caps, the longest-waiting eviction)
  // and starts watching its handshake, or closes it.
  void Admit(int fd, const std::string& ip);
  // Hands `c` over once its preface and first frame header are there, or as
  // soon as its bytes cannot be HTTP/2 (gRPC answers those itself); closes
  // it when the client has gone.
  void CheckHandshake(Connection* c);
  void HandOff(Connection* c);
  void Release(Connection* c, bool timed_out);
  void OnListenSocketBroken(int listen_fd, int error);
  void SetListening(bool on);
  void PauseAccepting();
  // The timers, in the order the loop runs them after each wait.
  void ResumeAcceptingIfDue(Clock::time_point now);
  void ExpireHandshakes(Clock::time_point now);
  void GuardMemory(Clock::time_point now);
  void CheckHandedOff(Clock::time_point now);

  const Options& options_;
  ConnectionLimiter& limiter_;
  ConnectionMetrics* const metrics_;
  MemoryGuard memory_guard_;
  int port_ = 0;
  int epoll_fd_ = -1;
  int wake_fd_ = -1;
  int reserve_fd_ = -1;
  std::vector<int> listen_fds_;
  std::atomic<bool> stopping_{false};
  grpc::Server* server_ = nullptr;
  std::unordered_map<Connection*, std::unique_ptr<Connection>> connections_;
  // Connections in their handshake, oldest first (so also by deadline): at
  // the total cap the first one makes room for a new connection.
  std::list<Connection*> handshaking_;
  Clock::time_point accept_paused_until_{};
  bool accept_paused_ = false;
  Clock::time_point next_check_{};
  Clock::time_point next_memory_check_{};
  Clock::time_point next_trim_{};
};

GrpcListener::Loop::~Loop() {
  for (auto& [key, c] : connections_) {
    if (!c->handed_off && c->fd >= 0) close(c->fd);
    if (c->watch_fd >= 0) close(c->watch_fd);
  }
  for (int fd : listen_fds_) close(fd);
  if (reserve_fd_ >= 0) close(reserve_fd_);
  if (wake_fd_ >= 0) close(wake_fd_);
  if (epoll_fd_ >= 0) close(epoll_fd_);
}

absl::Status GrpcListener::Loop::Open(std::vector<int> listen_fds, int port) {
  listen_fds_ = std::move(listen_fds);
  port_ = port;
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  reserve_fd_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (epoll_fd_ < 0 || wake_fd_ < 0) {
    return absl::UnavailableError(ErrnoText(errno));
  }
  epoll_event wake{};
  wake.events = EPOLLIN;
  wake.data.u64 = kWakeTag;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &wake);
  return absl::OkStatus();
}

void GrpcListener::Loop::Register(grpc::Server* server) {
  server_ = server;
  for (std::size_t i = 0; i < listen_fds_.size(); ++i) {
    epoll_event event{};
    event.events = EPOLLIN;
    event.data.u64 = kListenTagBase + i;
    epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fds_[i], &event);
  }
}

void GrpcListener::Loop::Wake() {
  stopping_.store(true, std::memory_order_release);
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = write(wake_fd_, &one, sizeof one);
}

void GrpcListener::Loop::ReleaseAll() {
  for (auto& [key, c] : connections_) limiter_.Release(c->peer_ip);
}

void GrpcListener::Loop::Run() {
  std::array<epoll_event, kMaxEvents> events{};
  next_check_ = Clock::now() + kHandedOffCheckInterval;
  while (!stopping_.load(std::memory_order_acquire)) {
    const int n =
        epoll_wait(epoll_fd_, events.data(), kMaxEvents, WaitMilliseconds());
    for (int i = 0; i < n; ++i) {
      const std::uint64_t tag = events[i].data.u64;
      if (tag == kWakeTag) continue;
      if (tag < kListenTagBase + listen_fds_.size()) {
        OnListenReady(listen_fds_[tag - kListenTagBase]);
      } else {
        OnConnectionEvent(static_cast<Connection*>(events[i].data.ptr));
      }
    }
    const auto now = Clock::now();
    ResumeAcceptingIfDue(now);
    ExpireHandshakes(now);
    GuardMemory(now);
    CheckHandedOff(now);
  }
}

// Until the next handshake deadline, pause end or check (at most a second).
int GrpcListener::Loop::WaitMilliseconds() const {
  Clock::time_point wake_at = next_check_;
  if (memory_guard_.enabled()) wake_at = std::min(wake_at, next_memory_check_);
  if (accept_paused_) wake_at = std::min(wake_at, accept_paused_until_);
  if (!handshaking_.empty()) {
    wake_at = std::min(wake_at, handshaking_.front()->deadline);
  }
  const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(
      wake_at - Clock::now());
  return static_cast<int>(std::clamp<long long>(wait.count() + 1, 0, 1000));
}

void GrpcListener::Loop::OnListenReady(int listen_fd) {
  // A bounded batch, so handshakes and closes are not starved.
  for (int k = 0; k < kMaxEvents; ++k) {
    switch (AcceptOne(listen_fd)) {
      case Accepted::kMore:
        continue;
      case Accepted::kDrained:
      case Accepted::kBroken:
        return;
      case Accepted::kPause:
        PauseAccepting();
        return;
    }
  }
}

void GrpcListener::Loop::OnConnectionEvent(Connection* c) {
  if (connections_.count(c) == 0) return;  // gone this round
  if (c->handed_off) {
    Release(c, false);  // shut down by gRPC, or closed by the peer
  } else {
    CheckHandshake(c);
  }
}

GrpcListener::Loop::Accepted GrpcListener::Loop::AcceptOne(int listen_fd) {
  sockaddr_storage peer{};
  socklen_t length = sizeof peer;
  const int fd = accept4(listen_fd, reinterpret_cast<sockaddr*>(&peer), &length,
                         SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd >= 0) {
    Admit(fd, PeerIp(peer));
    return Accepted::kMore;
  }
  const int error = errno;
  if (error == EMFILE || error == ENFILE) return RefuseWithReserve(listen_fd);
  if (error == ENOBUFS || error == ENOMEM) return Accepted::kPause;
  if (error == EAGAIN) return Accepted::kDrained;
  if (ConcernsOneConnection(error)) return Accepted::kMore;
  // The listening socket itself is broken (EBADF, EINVAL after a shutdown,
  // ENOTSOCK ...): it will never accept again.
  OnListenSocketBroken(listen_fd, error);
  return Accepted::kBroken;
}

GrpcListener::Loop::Accepted GrpcListener::Loop::RefuseWithReserve(
    int listen_fd) {
  if (reserve_fd_ < 0) return Accepted::kPause;
  close(reserve_fd_);
  const int refused =
      accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (refused >= 0) {
    close(refused);
    if (metrics_ != nullptr) {
      metrics_->RecordClosed(Frontend::kGrpc, CloseReason::kMaxConnections);
    }
  }
  reserve_fd_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
  return refused >= 0 ? Accepted::kMore : Accepted::kPause;
}

void GrpcListener::Loop::Admit(int fd, const std::string& ip) {
  const ConnectionLimiter::Admission admission =
      AdmitEvictingLongestWaiting(limiter_, ip, [this] {
        if (handshaking_.empty()) return false;
        Release(handshaking_.front(), false);
        return true;
      });
  if (admission != ConnectionLimiter::Admission::kAdmitted) {
    close(fd);  // counted by the limiter
    return;
  }
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  auto owned = std::make_unique<Connection>();
  Connection* c = owned.get();
  c->fd = fd;
  c->peer_ip = ip;
  c->deadline = Clock::now() + options_.handshake_timeout;
  c->in_handshake = handshaking_.insert(handshaking_.end(), c);
  connections_.emplace(c, std::move(owned));
  epoll_event event{};
  event.events = EPOLLIN | EPOLLRDHUP | EPOLLET;
  event.data.ptr = c;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &event);
  CheckHandshake(c);  // bytes may be there already
}

void GrpcListener::Loop::CheckHandshake(Connection* c) {
  std::array<unsigned char, kHandshakeBytes> head{};
  const ssize_t n = recv(c->fd, head.data(), head.size(), MSG_PEEK);
  if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
    Release(c, false);
    return;
  }
  if (n < 0) return;
  const auto got = static_cast<std::size_t>(n);
  const std::size_t preface_part = std::min(got, kPreface.size());
  const bool preface_ok =
      std::memcmp(head.data(), kPreface.data(), preface_part) == 0;
  // A first frame other than SETTINGS goes to gRPC too, which answers the
  // protocol error itself.
  if (!preface_ok || got == kHandshakeBytes) HandOff(c);
}

void GrpcListener::Loop::HandOff(Connection* c) {
  epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c->fd, nullptr);
  c->watch_fd = fcntl(c->fd, F_DUPFD_CLOEXEC, 0);
  if (c->watch_fd < 0) {  // no descriptor to watch it with: refuse it
    Release(c, false);
    return;
  }
  c->inode = InodeOf(c->fd);
  c->handed_off = true;
  handshaking_.erase(c->in_handshake);
  epoll_event event{};
  event.events = EPOLLRDHUP;  // EPOLLHUP and EPOLLERR always
  event.data.ptr = c;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, c->watch_fd, &event);
  grpc::AddInsecureChannelFromFd(server_, c->fd);
}

void GrpcListener::Loop::Release(Connection* c, bool timed_out) {
  if (c->handed_off) {
    close(c->watch_fd);  // drops the epoll registration too
  } else {
    close(c->fd);
    handshaking_.erase(c->in_handshake);
  }
  if (timed_out && metrics_ != nullptr) {
    metrics_->RecordClosed(Frontend::kGrpc, CloseReason::kHandshakeTimeout);
  }
  limiter_.Release(c->peer_ip);
  connections_.erase(c);
}

void GrpcListener::Loop::OnListenSocketBroken(int listen_fd, int error) {
  // Logged like gRPC's own "Failed accept4" line.
  std::fprintf(stderr, "E grpc_listener] accept on port %d: %s\n", port_,
               ErrnoText(error).c_str());
  epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd, nullptr);
  ReportAcceptFailure();
}

void GrpcListener::Loop::SetListening(bool on) {
  for (std::size_t i = 0; i < listen_fds_.size(); ++i) {
    epoll_event event{};
    event.events = on ? static_cast<std::uint32_t>(EPOLLIN) : 0u;
    event.data.u64 = kListenTagBase + i;
    epoll_ctl(epoll_fd_, EPOLL_CTL_MOD, listen_fds_[i], &event);
  }
}

void GrpcListener::Loop::PauseAccepting() {
  accept_paused_ = true;
  accept_paused_until_ = Clock::now() + kAcceptBackoff;
  SetListening(false);
}

void GrpcListener::Loop::ResumeAcceptingIfDue(Clock::time_point now) {
  if (accept_paused_ && now >= accept_paused_until_) {
    accept_paused_ = false;
    SetListening(true);
  }
}

void GrpcListener::Loop::ExpireHandshakes(Clock::time_point now) {
  while (!handshaking_.empty() && now >= handshaking_.front()->deadline) {
    Release(handshaking_.front(), true);
  }
}

void GrpcListener::Loop::GuardMemory(Clock::time_point now) {
  if (!memory_guard_.enabled() || now < next_memory_check_) return;
  next_memory_check_ = now + kMemoryCheckInterval;
  const std::size_t resident = ResidentBytes();
  std::vector<MemoryGuard::Reading> readings;
  // A getsockopt per connection, so only once the guard reads them.
  if (memory_guard_.Watches(resident)) {
    readings.reserve(connections_.size());
    for (const auto& [key, c] : connections_) {
      if (!c->handed_off || c->shed) continue;
      readings.push_back({GuardId(c.get()), BytesReceived(c->watch_fd)});
    }
  }
  const MemoryGuard::Verdict verdict = memory_guard_.Look(resident, readings);
  for (const std::uint64_t id : verdict.shed) {
    auto* c = reinterpret_cast<Connection*>(static_cast<std::uintptr_t>(id));
    c->shed = true;
    // A TCP disconnect: resets the peer and drops the bytes gRPC has not
    // read yet; gRPC's next read fails and it closes its descriptor (the
    // watch then reports the connection released).
    sockaddr unspecified{};
    unspecified.sa_family = AF_UNSPEC;
    connect(c->watch_fd, &unspecified, sizeof unspecified);
    if (metrics_ != nullptr) {
      metrics_->RecordClosed(Frontend::kGrpc, CloseReason::kMemoryPressure);
    }
  }
  // glibc keeps freed heap for reuse; hand it back while over (not more
  // often: a trim holds the allocator's locks).
  if (verdict.over && now >= next_trim_) {
    next_trim_ = now + kTrimInterval;
    malloc_trim(0);
  }
}

void GrpcListener::Loop::CheckHandedOff(Clock::time_point now) {
  if (now < next_check_) return;
  next_check_ = now + kHandedOffCheckInterval;
  std::vector<Connection*> closed;
  for (const auto& [key, c] : connections_) {
    if (c->handed_off && InodeOf(c->fd) != c->inode) closed.push_back(c.get());
  }
  for (Connection* c : closed) Release(c, false);
}

GrpcListener::GrpcListener(const Options& options, ConnectionMetrics* metrics)
    : options_(options),
      limiter_(Frontend::kGrpc, options.limits, metrics),
      metrics_(metrics),
      loop_(std::make_unique<Loop>(options_, limiter_, metrics)) {}

GrpcListener::~GrpcListener() { Stop(); }

absl::StatusOr<std::unique_ptr<GrpcListener>> GrpcListener::Bind(
    const Options& options, ConnectionMetrics* metrics) {
  const auto fail = [&options](absl::string_view why) {
    return absl::UnavailableError("cannot listen for gRPC on " +
                                  options.listen + " (" + std::string(why) +
                                  ")");
  };
  const absl::StatusOr<ListenAddress> address =
      ParseListenAddress(options.listen);
  if (!address.ok()) return fail(address.status().message());
  absl::StatusOr<BoundSockets> bound =
      BindListenAddress(*address, kListenBacklog);
  if (!bound.ok()) return fail(bound.status().message());
  std::unique_ptr<GrpcListener> made(new GrpcListener(options, metrics));
  made->port_ = bound->port;
  if (absl::Status opened =
          made->loop_->Open(std::move(bound->fds), bound->port);
      !opened.ok()) {
    return fail(opened.message());
  }
  return made;
}

void GrpcListener::Start(grpc::Server* server) {
  loop_->Register(server);
  thread_ = std::thread([this] { loop_->Run(); });
}

void GrpcListener::Stop() {
  if (!thread_.joinable()) return;
  loop_->Wake();
  thread_.join();
  loop_->ReleaseAll();
  loop_.reset();
}

}  // namespace ik::server
