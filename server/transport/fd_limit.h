// The process's open-file limit: raised to the hard limit at start, and the
// connection cap derived from it.
#ifndef IK_SERVER_FD_LIMIT_H_
#define IK_SERVER_FD_LIMIT_H_

#include <cstddef>

namespace ik::server {

// Raises RLIMIT_NOFILE's soft limit to its hard limit (a systemd service
// starts at 1024 soft, 512 Ki hard) and returns the soft limit now in force
// (unchanged when raising fails, e.g. under `prlimit --nofile=N:N`).
std::size_t RaiseOpenFileLimit();

// Connections always left to the rest of ikd (listeners, epoll and event
// descriptors, gRPC's own, the HTTP and /metrics connections, files): a
// quarter of the limit, at least 64.
std::size_t ReservedDescriptors(std::size_t open_file_limit);

// Upper bound of the default gRPC connection cap, whatever the limit: each
// connection holds gRPC transport buffers (tens of KiB to MiB under load)
// from the shared resource quota.
inline constexpr std::size_t kMaxDefaultConnections = 4096;

// The default --max-connections for `open_file_limit`: each plaintext
// connection costs two descriptors (gRPC's and the listener's watch on it,
// server/transport/grpc_listener.h), after ReservedDescriptors; in [1,
// kMaxDefaultConnections]. 1024 -> 384; 20000 and more -> 4096.
std::size_t DefaultMaxConnections(std::size_t open_file_limit);

}  // namespace ik::server

#endif  // IK_SERVER_FD_LIMIT_H_
