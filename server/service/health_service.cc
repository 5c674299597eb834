// ikd's grpc.health.v1.Health; see health_service.h.
#include "server/service/health_service.h"

#include <optional>
#include <utility>

namespace ik::server {

using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

// Writes the latest status (collapsing changes that come faster than the
// client reads), one write at a time.
class HealthService::WatchReactor final
    : public grpc::ServerWriteReactor<HealthCheckResponse> {
 public:
  WatchReactor(HealthService* service, std::string name, CallTracker* calls)
      : tracked_(calls), service_(service), name_(std::move(name)) {}

  const std::string& name() const { return name_; }

  void Send(HealthCheckResponse::ServingStatus status) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    if (writing_) {
      pending_ = status;
      return;
    }
    StartWriteLocked(status);
  }

  // Finishes the watch once every status it was sent has been written,
  // so that a drain's NOT_SERVING always reaches the watcher before the
  // stream ends.
  void End() {
    std::lock_guard<std::mutex> lock(mutex_);
    ending_ = true;
    if (!writing_) FinishLocked(EndStatus());
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard<std::mutex> lock(mutex_);
    writing_ = false;
    if (!ok) {
      FinishLocked(grpc::Status(grpc::StatusCode::CANCELLED,
                                "health watch closed by the client"));
    } else if (pending_.has_value()) {
      const auto status = *pending_;
      pending_.reset();
      StartWriteLocked(status);
    } else if (ending_) {
      FinishLocked(EndStatus());
    }
  }

  void OnCancel() override {
    std::lock_guard<std::mutex> lock(mutex_);
    FinishLocked(
        grpc::Status(grpc::StatusCode::CANCELLED, "health watch cancelled"));
  }

  void OnDone() override {
    service_->Forget(this);
    delete this;
  }

 private:
  static grpc::Status EndStatus() {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                        "ikd is shutting down; retry on another replica");
  }

  void StartWriteLocked(HealthCheckResponse::ServingStatus status) {
    response_.set_status(status);
    writing_ = true;
    StartWrite(&response_);
  }

  void FinishLocked(const grpc::Status& status) {
    if (finished_) return;
    finished_ = true;
    Finish(status);
  }

  // First, so that the call counts as live until everything else is gone.
  const CallTracker::Scope tracked_;
  HealthService* const service_;
  const std::string name_;
  std::mutex mutex_;
  HealthCheckResponse response_;
  std::optional<HealthCheckResponse::ServingStatus> pending_;
  bool writing_ = false;
  bool ending_ = false;
  bool finished_ = false;
};

HealthService::HealthService(const std::vector<std::string>& services,
                             CallTracker* calls)
    : calls_(calls) {
  for (const std::string& name : services) {
    statuses_[name] = HealthCheckResponse::SERVING;
  }
}

void HealthService::SetServing(bool serving) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [name, status] : statuses_) {
    status = serving ? HealthCheckResponse::SERVING
                     : HealthCheckResponse::NOT_SERVING;
  }
  for (WatchReactor* watch : watches_) watch->Send(StatusLocked(watch->name()));
}

void HealthService::EndWatches() {
  std::lock_guard<std::mutex> lock(mutex_);
  ended_ = true;
  for (WatchReactor* watch : watches_) watch->End();
}

grpc::ServerUnaryReactor* HealthService::Check(
    grpc::CallbackServerContext* context, const HealthCheckRequest* request,
    HealthCheckResponse* response) {
  grpc::ServerUnaryReactor* reactor = new TrackedUnaryReactor(calls_);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = statuses_.find(request->service());
  if (it == statuses_.end()) {
    reactor->Finish(
        grpc::Status(grpc::StatusCode::NOT_FOUND, "service name unknown"));
  } else {
    response->set_status(it->second);
    reactor->Finish(grpc::Status::OK);
  }
  return reactor;
}

grpc::ServerWriteReactor<HealthCheckResponse>* HealthService::Watch(
    grpc::CallbackServerContext* context, const HealthCheckRequest* request) {
  auto* watch = new WatchReactor(this, request->service(), calls_);
  std::lock_guard<std::mutex> lock(mutex_);
  watches_.insert(watch);
  // A watch opened once the drain is over still gets NOT_SERVING first.
  watch->Send(StatusLocked(request->service()));
  if (ended_) watch->End();
  return watch;
}

HealthCheckResponse::ServingStatus HealthService::StatusLocked(
    const std::string& name) {
  const auto it = statuses_.find(name);
  return it == statuses_.end() ? HealthCheckResponse::SERVICE_UNKNOWN
                               : it->second;
}

void HealthService::Forget(WatchReactor* watch) {
  std::lock_guard<std::mutex> lock(mutex_);
  watches_.erase(watch);
}

}  // namespace ik::server
