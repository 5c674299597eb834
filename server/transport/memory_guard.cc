// What the memory guard sheds; see memory_guard.h.
#include "server/transport/memory_guard.h"

#include <algorithm>
#include <utility>

namespace ik::server {

MemoryGuard::Verdict MemoryGuard::Look(
    std::size_t resident_bytes, const std::vector<Reading>& connections) {
  Verdict verdict;
  if (!Watches(resident_bytes)) {
    watching_ = false;
    seen_.clear();
    return verdict;
  }
  verdict.over = resident_bytes > bound_bytes_;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> busy;  // bytes, id
  std::unordered_map<std::uint64_t, std::uint64_t> seen;
  seen.reserve(connections.size());
  for (const Reading& c : connections) {
    const auto before = seen_.find(c.id);
    const std::uint64_t received =
        c.bytes_received - (before == seen_.end() ? 0 : before->second);
    seen.emplace(c.id, c.bytes_received);
    if (verdict.over && watching_ && received >= kMinShedBytes) {
      busy.emplace_back(received, c.id);
    }
  }
  std::sort(busy.begin(), busy.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [received, id] : busy) verdict.shed.push_back(id);
  seen_ = std::move(seen);
  watching_ = true;
  return verdict;
}

}  // namespace ik::server
