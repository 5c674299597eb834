// The plaintext gRPC listener's memory guard (grpc_listener.h, "Memory
// guard"), on its own so that a test can drive it: the listener reads the
// process's resident memory and each handed-off connection's received-byte
// count (tcpi_bytes_received) every kMemoryCheckInterval and passes them to
// Look, which says which connections to shed. It owns no socket and reads
// no clock.
#ifndef IK_SERVER_MEMORY_GUARD_H_
#define IK_SERVER_MEMORY_GUARD_H_

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace ik::server {

// A connection that received less than this since the guard's previous look
// (one kMemoryCheckInterval, grpc_listener.h: about 100 KB/s; a rapid-reset
// stream is ~100 bytes) is never shed: an idle or lightly used client is
// not the cause.
inline constexpr std::uint64_t kMinShedBytes = 2 * 1024;

class MemoryGuard {
 public:
  // One connection as the listener sees it: an id of its choice (stable
  // while the connection lives) and the bytes it has received since it was
  // accepted.
  struct Reading {
    std::uint64_t id = 0;
    std::uint64_t bytes_received = 0;
  };
  struct Verdict {
    // Connections to shed, the one that received most since the previous
    // look first: every one that received at least kMinShedBytes.
    std::vector<std::uint64_t> shed;
    // Resident memory is above the bound (the listener then also hands
    // freed heap back to the system, at most once a second).
    bool over = false;
  };

  // Sheds while resident memory is above `bound_bytes`; 0 = never.
  explicit MemoryGuard(std::size_t bound_bytes) : bound_bytes_(bound_bytes) {}

  bool enabled() const { return bound_bytes_ > 0; }
  // Whether a look at `resident_bytes` reads the connections' counts: from
  // three quarters of the bound. Below it the caller may pass none (reading
  // them costs a system call each).
  bool Watches(std::size_t resident_bytes) const {
    return enabled() && resident_bytes > bound_bytes_ / 4 * 3;
  }

  // One look. Below three quarters of the bound it forgets every count;
  // from there it remembers what each connection has received, and above
  // the bound it sheds those that received kMinShedBytes or more since its
  // previous look (the first look after a calm spell only remembers, so a
  // connection is never judged by bytes from before the pressure). A
  // connection the guard has not seen counts from 0. `connections` are the
  // ones still served (shed ones left out): counts of others are forgotten.
  Verdict Look(std::size_t resident_bytes,
               const std::vector<Reading>& connections);

 private:
  const std::size_t bound_bytes_;
  // Whether the previous look remembered counts.
  bool watching_ = false;
  std::unordered_map<std::uint64_t, std::uint64_t> seen_;
};

}  // namespace ik::server

#endif  // IK_SERVER_MEMORY_GUARD_H_
