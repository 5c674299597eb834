// ikd's wiring: gRPC server, worker pool, metrics exposer.
#include "server/ikd_server.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <exception>
#include <thread>

#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "prometheus/exposer.h"
#include "prometheus/registry.h"
#include "server/ik_service.h"
#include "server/service_metrics.h"
#include "server/worker_pool.h"

namespace ik::server {
namespace {

// Two packed doubles per target.
constexpr std::size_t kBytesPerTarget = 2 * sizeof(double);
// Limb, bend, tolerance, field tags and gRPC framing.
constexpr std::size_t kMessageHeadroomBytes = 64 * 1024;
// Queued large batches per worker before RESOURCE_EXHAUSTED.
constexpr std::size_t kQueuedBatchesPerWorker = 4;

constexpr char kServiceName[] = "ik.v1.IkService";

constexpr std::chrono::milliseconds kDrainPollInterval{5};

// "host" part of "host:port" (IPv6 hosts keep their brackets).
std::string HostOf(const std::string& address) {
  const std::size_t colon = address.rfind(':');
  return colon == std::string::npos ? address : address.substr(0, colon);
}

}  // namespace

std::size_t MaxReceiveMessageBytes(std::size_t max_batch) {
  return max_batch * kBytesPerTarget + kMessageHeadroomBytes;
}

std::size_t MaxBatchLimit() {
  return (static_cast<std::size_t>(INT_MAX) - kMessageHeadroomBytes) /
         kBytesPerTarget;
}

struct IkdServer::State {
  std::shared_ptr<prometheus::Registry> registry =
      std::make_shared<prometheus::Registry>();
  std::unique_ptr<ServiceMetrics> metrics;
  std::unique_ptr<WorkerPool> pool;
  std::unique_ptr<IkService> service;
  std::unique_ptr<grpc::Server> server;
  std::unique_ptr<prometheus::Exposer> exposer;
  std::chrono::duration<double> grace_period{0};
  bool shut_down = false;
};

IkdServer::IkdServer(std::unique_ptr<State> state) : state_(std::move(state)) {}

IkdServer::~IkdServer() { Shutdown(); }

grpc::Status IkdServer::Start(const ServerOptions& options,
                              std::unique_ptr<IkdServer>* server) {
  using grpc::Status;
  using grpc::StatusCode;
  if (options.max_batch < 1 || options.max_batch > MaxBatchLimit()) {
    return Status(StatusCode::INVALID_ARGUMENT,
                  "--max-batch must be in [1, " +
                      std::to_string(MaxBatchLimit()) + "], got " +
                      std::to_string(options.max_batch));
  }
  if (!(options.grace_period_seconds >= 0.0)) {
    return Status(StatusCode::INVALID_ARGUMENT,
                  "--grace-period must be >= 0 seconds");
  }
  auto state = std::make_unique<State>();
  state->grace_period =
      std::chrono::duration<double>(options.grace_period_seconds);
  std::string metrics_address;
  if (!options.metrics_listen.empty()) {
    try {
      state->exposer =
          std::make_unique<prometheus::Exposer>(options.metrics_listen);
    } catch (const std::exception& e) {
      return Status(StatusCode::UNAVAILABLE,
                    "cannot serve metrics on " + options.metrics_listen +
                        ": " + e.what());
    }
    state->exposer->RegisterCollectable(state->registry);
    const auto ports = state->exposer->GetListeningPorts();
    metrics_address = HostOf(options.metrics_listen) + ":" +
                      std::to_string(ports.empty() ? 0 : ports.front());
  }
  state->metrics = std::make_unique<ServiceMetrics>(*state->registry);
  const std::size_t threads =
      options.threads > 0
          ? options.threads
          : std::max<std::size_t>(1, std::thread::hardware_concurrency());
  state->pool = std::make_unique<WorkerPool>(
      threads, threads * kQueuedBatchesPerWorker);
  state->service = std::make_unique<IkService>(
      IkService::Options{.max_batch = options.max_batch}, *state->metrics,
      *state->pool, nullptr);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int selected_port = 0;
  builder.AddListeningPort(options.listen, grpc::InsecureServerCredentials(),
                           &selected_port);
  // gRPC sets SO_REUSEPORT by default, which would let a second ikd bind the
  // same port and silently split the traffic; a taken port must be an error.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.SetMaxReceiveMessageSize(
      static_cast<int>(MaxReceiveMessageBytes(options.max_batch)));
  builder.RegisterService(state->service.get());
  state->server = builder.BuildAndStart();
  if (state->server == nullptr || selected_port == 0) {
    return Status(StatusCode::UNAVAILABLE,
                  "cannot listen for gRPC on " + options.listen +
                      " (address in use or invalid)");
  }
  grpc::HealthCheckServiceInterface* health =
      state->server->GetHealthCheckService();
  health->SetServingStatus("", true);
  health->SetServingStatus(kServiceName, true);

  server->reset(new IkdServer(std::move(state)));
  (*server)->grpc_address_ =
      HostOf(options.listen) + ":" + std::to_string(selected_port);
  (*server)->metrics_address_ = metrics_address;
  return Status::OK;
}

void IkdServer::Shutdown() {
  if (state_ == nullptr || state_->shut_down) return;
  state_->shut_down = true;
  // Health watchers see the drain first; then new calls are refused with
  // UNAVAILABLE while running ones get the grace period. gRPC's own
  // Shutdown(deadline) would also wait out the deadline for idle connected
  // clients, so ikd drains by its own count of calls in flight and then
  // shuts gRPC down at once, cancelling whatever is left.
  state_->server->GetHealthCheckService()->SetServingStatus(false);
  state_->service->StartDraining();
  const auto give_up = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::nanoseconds>(
                           state_->grace_period);
  while (state_->metrics->calls_in_flight() > 0 &&
         std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(kDrainPollInterval);
  }
  state_->server->Shutdown(std::chrono::system_clock::now());
  state_->server->Wait();
  state_->pool.reset();  // runs any batch still queued, then joins
  state_->exposer.reset();
}

}  // namespace ik::server
