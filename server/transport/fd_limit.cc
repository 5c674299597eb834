// The open-file limit; see fd_limit.h.
#include "server/transport/fd_limit.h"

#include <sys/resource.h>

#include <algorithm>

namespace ik::server {
namespace {

constexpr std::size_t kMinReservedDescriptors = 64;
// A plaintext connection: gRPC's descriptor and the listener's duplicate.
constexpr std::size_t kDescriptorsPerConnection = 2;

}  // namespace

std::size_t RaiseOpenFileLimit() {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return 0;
  if (limit.rlim_cur < limit.rlim_max) {
    rlimit raised = limit;
    raised.rlim_cur = limit.rlim_max;
    if (setrlimit(RLIMIT_NOFILE, &raised) == 0) limit = raised;
  }
  return static_cast<std::size_t>(limit.rlim_cur);
}

std::size_t ReservedDescriptors(std::size_t open_file_limit) {
  return std::max(kMinReservedDescriptors, open_file_limit / 4);
}

std::size_t DefaultMaxConnections(std::size_t open_file_limit) {
  const std::size_t reserved = ReservedDescriptors(open_file_limit);
  const std::size_t usable =
      open_file_limit > reserved ? open_file_limit - reserved : 0;
  return std::clamp<std::size_t>(usable / kDescriptorsPerConnection, 1,
                                 kMaxDefaultConnections);
}

}  // namespace ik::server
