// grpc.health.v1.Health for ikd: Check and Watch over a fixed set of
// service names, flipped to NOT_SERVING when ikd drains and ending every
// Watch when the drain is over.
//
// gRPC's default health service never ends a Watch itself, so open watches
// would hold gRPC's Shutdown(deadline) to its deadline; this one ends them
// (after their last status has been written) once IkdServer's drain is
// over, letting gRPC's shutdown wait only for real calls.
#ifndef IK_SERVER_HEALTH_SERVICE_H_
#define IK_SERVER_HEALTH_SERVICE_H_

#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "server/service/call_tracker.h"

namespace ik::server {

// Thread-safe. Must outlive the gRPC server it is registered with (its
// watches call back into it until they are done).
class HealthService final : public grpc::health::v1::Health::CallbackService {
 public:
  // `services` are known and SERVING; any other name is unknown (Check:
  // NOT_FOUND "service name unknown"; Watch: SERVICE_UNKNOWN). Every call is
  // counted in `calls` (borrowed; null counts nothing) until gRPC is done
  // with it, for the drain.
  explicit HealthService(const std::vector<std::string>& services,
                         CallTracker* calls = nullptr);

  // Sets every known service's status and tells their watchers. A watcher
  // that reads slower than the status changes gets the latest status.
  void SetServing(bool serving);

  // Ends every watch with UNAVAILABLE "ikd is shutting down; retry on
  // another replica" once what it was sent has been written, and ends any
  // watch opened later the same way right after its first status.
  void EndWatches();

  grpc::ServerUnaryReactor* Check(
      grpc::CallbackServerContext* context,
      const grpc::health::v1::HealthCheckRequest* request,
      grpc::health::v1::HealthCheckResponse* response) override;

  grpc::ServerWriteReactor<grpc::health::v1::HealthCheckResponse>* Watch(
      grpc::CallbackServerContext* context,
      const grpc::health::v1::HealthCheckRequest* request) override;

 private:
  class WatchReactor;

  grpc::health::v1::HealthCheckResponse::ServingStatus StatusLocked(
      const std::string& name);
  void Forget(WatchReactor* watch);

  std::mutex mutex_;
  std::map<std::string, grpc::health::v1::HealthCheckResponse::ServingStatus>
      statuses_;
  std::set<WatchReactor*> watches_;
  bool ended_ = false;
  CallTracker* const calls_;
};

}  // namespace ik::server

#endif  // IK_SERVER_HEALTH_SERVICE_H_
