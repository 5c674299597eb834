// The listen-address parser and the bind-every-address rule; see
// listen_address.h.
#include "server/transport/listen_address.h"

#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace ik::server {
namespace {

bool IsEveryAddress(const std::string& host) {
  return host.empty() || host == "0.0.0.0" || host == "::";
}

void SetPort(addrinfo* ai, int port) {
  const auto network_port = htons(static_cast<std::uint16_t>(port));
  if (ai->ai_family == AF_INET) {
    reinterpret_cast<sockaddr_in*>(ai->ai_addr)->sin_port = network_port;
  } else if (ai->ai_family == AF_INET6) {
    reinterpret_cast<sockaddr_in6*>(ai->ai_addr)->sin6_port = network_port;
  }
}

int LocalPort(int fd) {
  sockaddr_storage local{};
  socklen_t length = sizeof local;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length) != 0) {
    return 0;
  }
  return ntohs(local.ss_family == AF_INET
                   ? reinterpret_cast<sockaddr_in*>(&local)->sin_port
                   : reinterpret_cast<sockaddr_in6*>(&local)->sin6_port);
}

}  // namespace

absl::StatusOr<ListenAddress> ParseListenAddress(std::string_view text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon + 1 == text.size()) {
    return absl::InvalidArgumentError("expected host:port");
  }
  ListenAddress address;
  address.host = std::string(text.substr(0, colon));
  address.port = std::string(text.substr(colon + 1));
  if (address.host.size() >= 2 && address.host.front() == '[' &&
      address.host.back() == ']') {
    address.host = address.host.substr(1, address.host.size() - 2);
  }
  return address;
}

std::string ListenHostAsWritten(std::string_view text) {
  const std::size_t colon = text.rfind(':');
  return std::string(colon == std::string_view::npos ? text
                                                     : text.substr(0, colon));
}

absl::StatusOr<BoundSockets> BindListenAddress(const ListenAddress& address,
                                               int backlog) {
  const bool every = IsEveryAddress(address.host);
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  hints.ai_family = every ? AF_INET6 : AF_UNSPEC;
  addrinfo* found = nullptr;
  int gai = getaddrinfo(every ? nullptr : address.host.c_str(),
                        address.port.c_str(), &hints, &found);
  if (gai != 0 && every) {
    // No IPv6 on this host: every IPv4 address instead.
    hints.ai_family = AF_INET;
    gai = getaddrinfo(nullptr, address.port.c_str(), &hints, &found);
  }
  if (gai != 0) return absl::UnavailableError(gai_strerror(gai));

  BoundSockets bound;
  std::string error;
  const auto fail = [&bound, found](const std::string& why) {
    for (int fd : bound.fds) close(fd);
    freeaddrinfo(found);
    return absl::UnavailableError(why);
  };
  for (addrinfo* ai = found; ai != nullptr; ai = ai->ai_next) {
    const int fd =
        socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
               ai->ai_protocol);
    if (fd < 0) {
      // A family this host cannot open (IPv6 disabled): the others serve.
      error = std::strerror(errno);
      continue;
    }
    const int one = 1, zero = 0;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (ai->ai_family == AF_INET6 && every) {
      setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &zero, sizeof zero);
    }
    // Every address on the same port: the first one's, when 0 was asked.
    if (bound.port != 0) SetPort(ai, bound.port);
    if (bind(fd, ai->ai_addr, ai->ai_addrlen) != 0 ||
        listen(fd, backlog) != 0) {
      error = std::strerror(errno);
      close(fd);
      return fail(error);
    }
    bound.port = LocalPort(fd);
    bound.fds.push_back(fd);
  }
  if (bound.fds.empty()) return fail(error.empty() ? "no address" : error);
  freeaddrinfo(found);
  return bound;
}

}  // namespace ik::server
