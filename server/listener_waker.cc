// See listener_waker.h.
#include "server/listener_waker.h"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace ik::server {

void RunWhileWakingListener(const std::string& address,
                            const std::function<void()>& stop) {
  std::atomic<bool> stopped{false};
  std::thread waker([&stopped, &address] {
    const std::size_t colon = address.rfind(':');
    std::string host = address.substr(0, colon);
    if (host.size() > 1 && host.front() == '[')
      host = host.substr(1, host.size() - 2);
    const std::string port = address.substr(colon + 1);
    addrinfo hints{};
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_NUMERICHOST | AI_NUMERICSERV;
    addrinfo* resolved = nullptr;
    if (getaddrinfo(host == "0.0.0.0" ? "127.0.0.1"
                    : host == "::"    ? "::1"
                                      : host.c_str(),
                    port.c_str(), &hints, &resolved) != 0) {
      return;
    }
    while (!stopped.load()) {
      const int fd = socket(resolved->ai_family, SOCK_STREAM, 0);
      if (fd >= 0) {
        connect(fd, resolved->ai_addr, resolved->ai_addrlen);
        close(fd);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    freeaddrinfo(resolved);
  });
  stop();
  stopped.store(true);
  waker.join();
}

}  // namespace ik::server
