// Counts the gRPC calls ikd's handlers have been handed and those gRPC is not
// yet done with, for the drain of a graceful shutdown. Counted by the
// reactors themselves, not by a server interceptor: gRPC runs an
// interceptor's hooks at every step of every call, which cost about a fifth
// of unary throughput.
#ifndef IK_SERVER_CALL_TRACKER_H_
#define IK_SERVER_CALL_TRACKER_H_

#include <atomic>
#include <cstdint>

#include "grpcpp/grpcpp.h"

namespace ik::server {

// Thread-safe.
class CallTracker {
 public:
  // Calls handed to a handler so far (never decreases).
  std::uint64_t started() const {
    return started_.load(std::memory_order_acquire);
  }
  // Calls handed to a handler that gRPC is not done with: a call is done
  // once its reactor's OnDone has run, after its status has been handed to
  // the transport (later than the handler finishing it).
  std::int64_t live() const { return live_.load(std::memory_order_acquire); }

  // Counts one call for as long as it exists: a reactor holds one as its
  // first member and deletes itself in OnDone. A null tracker counts nothing.
  class Scope {
   public:
    explicit Scope(CallTracker* tracker) : tracker_(tracker) {
      if (tracker_ == nullptr) return;
      tracker_->started_.fetch_add(1, std::memory_order_acq_rel);
      tracker_->live_.fetch_add(1, std::memory_order_acq_rel);
    }
    ~Scope() {
      if (tracker_ != nullptr) {
        tracker_->live_.fetch_sub(1, std::memory_order_acq_rel);
      }
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    CallTracker* const tracker_;
  };

 private:
  std::atomic<std::uint64_t> started_{0};
  std::atomic<std::int64_t> live_{0};
};

// Whether ikd's unary reactors let gRPC run their reactions (OnDone,
// OnCancel) on the thread that completed the call. gRPC hands the reactions
// of any other reactor to its executor thread: a thread switch per call,
// which cost ikd about a quarter more CPU per unary call than a server using
// context->DefaultReactor(). Only for reactions that never block: an atomic
// count, a metric, a delete (as gRPC's DefaultReactor's).
// InternalInlineable() is the hook gRPC's own reactors use, marked "not API"
// in grpcpp/support/server_callback.h; it is there in gRPC 1.51.
inline constexpr bool kInlineReactions = true;

// A unary reactor counted in a CallTracker until gRPC is done with its call:
// for handlers that would return context->DefaultReactor(), which has no
// OnDone to count in. Deletes itself.
class TrackedUnaryReactor final : public grpc::ServerUnaryReactor {
 public:
  explicit TrackedUnaryReactor(CallTracker* tracker) : scope_(tracker) {}
  void OnDone() override { delete this; }
  // See kInlineReactions.
  bool InternalInlineable() override { return kInlineReactions; }

 private:
  CallTracker::Scope scope_;
};

}  // namespace ik::server

#endif  // IK_SERVER_CALL_TRACKER_H_
