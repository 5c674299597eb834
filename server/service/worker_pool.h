// A fixed pool of threads with a bounded queue, for work too long to run on
// gRPC's callback threads (large SolveBatch calls).
#ifndef IK_SERVER_WORKER_POOL_H_
#define IK_SERVER_WORKER_POOL_H_

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ik::server {

// Thread-safe. The destructor runs every queued task, then joins.
class WorkerPool {
 public:
  // `threads` >= 1; at most `queue_capacity` tasks wait beyond the running
  // ones.
  WorkerPool(std::size_t threads, std::size_t queue_capacity);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues `task`; returns false (and drops it) when the queue is full, so
  // the caller can answer RESOURCE_EXHAUSTED instead of piling up memory.
  bool TrySubmit(std::function<void()> task);
  std::size_t size() const { return threads_.size(); }

 private:
  void Run();

  const std::size_t queue_capacity_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace ik::server

#endif  // IK_SERVER_WORKER_POOL_H_
