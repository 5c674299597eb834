// ikd's wiring: checks the options, then builds and starts the gRPC server
// (IkService, health, reflection) on its listener, the worker pool, the
// shadow verifier, /metrics and the HTTP/JSON gateway; drains them at
// shutdown.
#include "server/ikd_server.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/resource_quota.h"
#include "grpcpp/server_builder.h"
#include "prometheus/registry.h"
#include "server/gateway/http_gateway.h"
#include "server/gateway/metrics_endpoint.h"
#include "server/server_limits.h"
#include "server/service/call_tracker.h"
#include "server/service/health_service.h"
#include "server/service/ik_service.h"
#include "server/service/service_metrics.h"
#include "server/service/worker_pool.h"
#include "server/shadow/shadow_verifier.h"
#include "server/transport/connection_limiter.h"
#include "server/transport/grpc_listener.h"
#include "server/transport/listen_address.h"
#include "server/transport/transport_config.h"

namespace ik::server {
namespace {

constexpr char kServiceName[] = "ik.v1.IkService";

constexpr std::chrono::milliseconds kDrainPollInterval{5};
// The drain ends once nothing is in flight and no call has arrived for this
// long (or at the grace deadline).
constexpr std::chrono::milliseconds kDrainQuietTime{100};

// --threads, with 0 resolved to one worker per core.
std::size_t WorkerThreads(const ServerOptions& options) {
  return options.threads > 0
             ? options.threads
             : std::max<std::size_t>(1, std::thread::hardware_concurrency());
}

// ikd's own plaintext listener (server/transport/grpc_listener.h), which hands
// connections over to gRPC.
GrpcListener::Options ListenerOptions(const ServerOptions& options,
                                      std::size_t threads) {
  GrpcListener::Options listener;
  listener.listen = options.listen;
  listener.limits = {options.max_connections,
                     options.max_connections_per_client};
  listener.handshake_timeout = std::chrono::milliseconds(
      ChannelArgMilliseconds(options.handshake_timeout_seconds, INT_MAX));
  listener.shed_above_rss_bytes =
      MemoryGuardBytes(options.max_memory_mb, BatchLimitsOf(options), threads);
  return listener;
}

// gRPC's channel arguments (server/transport/transport_config.h).
TransportOptions TransportOptionsFor(const ServerOptions& options) {
  return {.max_receive_message_bytes =
              MaxReceiveMessageBytes(BatchLimitsOf(options)),
          .max_send_message_bytes = MaxSendMessageBytes(BatchLimitsOf(options)),
          .max_concurrent_streams = options.max_concurrent_streams,
          .max_memory_mb = options.max_memory_mb,
          .keepalive_seconds = options.keepalive_seconds,
          .keepalive_timeout_seconds = options.keepalive_timeout_seconds,
          .handshake_timeout_seconds = options.handshake_timeout_seconds,
          .max_connection_idle_seconds = options.max_connection_idle_seconds,
          .max_connection_age_seconds = options.max_connection_age_seconds,
          .max_connection_age_grace_seconds = options.grace_period_seconds};
}

// The PEM files of the --tls-* flags (server/transport/tls_credentials.h).
TlsFiles TlsFilesOf(const ServerOptions& options) {
  return {.cert = options.tls_cert,
          .key = options.tls_key,
          .client_ca = options.tls_client_ca};
}

}  // namespace

struct IkdServer::State {
  // /metrics on --metrics-listen; nothing when it is empty.
  absl::Status StartMetricsEndpoint(const ServerOptions& options);
  // IkService and what it borrows: its metrics, the worker pool (`threads`
  // workers) and the shadow verifier.
  void MakeService(const ServerOptions& options, std::size_t threads);
  // The gRPC server (IkService, health, reflection) with its transport
  // limits, on ikd's own listener (plaintext) or gRPC's (TLS); the port
  // bound.
  absl::StatusOr<int> StartGrpc(
      const ServerOptions& options, TlsMode tls_mode,
      const std::shared_ptr<grpc::ServerCredentials>& credentials,
      std::size_t threads);
  // The HTTP/JSON gateway on --http-listen; nothing when it is empty.
  absl::Status StartGateway(const ServerOptions& options);

  std::shared_ptr<prometheus::Registry> registry =
      std::make_shared<prometheus::Registry>();
  std::unique_ptr<ServiceMetrics> metrics;
  std::unique_ptr<WorkerPool> pool;
  // Before `service`, which borrows it; null when --verify-sample is 0.
  std::unique_ptr<ShadowVerifier> verifier;
  std::unique_ptr<IkService> service;
  // Before `server`, so that they outlive the server's last call.
  std::unique_ptr<HealthService> health;
  CallTracker calls;
  grpc::ResourceQuota quota{"ikd"};
  std::unique_ptr<grpc::Server> server;
  // ik_connections{frontend} and ik_connections_closed_total.
  std::unique_ptr<ConnectionMetrics> connections =
      std::make_unique<ConnectionMetrics>(*registry);
  // Null when --metrics-listen is empty.
  std::unique_ptr<MetricsEndpoint> metrics_endpoint;
  // Plaintext only (null with TLS); after `server`, so it stops first.
  std::unique_ptr<GrpcListener> grpc_listener;
  // Null when --http-listen is empty; borrows metrics and verifier.
  std::unique_ptr<HttpGateway> gateway;
  std::chrono::duration<double> grace_period{0};
  bool shut_down = false;
};

absl::Status IkdServer::State::StartMetricsEndpoint(
    const ServerOptions& options) {
  if (options.metrics_listen.empty()) return absl::OkStatus();
  absl::StatusOr<std::unique_ptr<MetricsEndpoint>> endpoint =
      MetricsEndpoint::Start(
          {.listen = options.metrics_listen, .limits = options.metrics_limits},
          *registry, connections.get());
  if (!endpoint.ok()) return endpoint.status();
  metrics_endpoint = *std::move(endpoint);
  return absl::OkStatus();
}

void IkdServer::State::MakeService(const ServerOptions& options,
                                   std::size_t threads) {
  metrics = std::make_unique<ServiceMetrics>(*registry);
  pool =
      std::make_unique<WorkerPool>(threads, threads * kQueuedBatchesPerWorker);
  if (options.verify_sample > 0.0) {
    ShadowVerifier::Options verifier_options;
    verifier_options.sample_fraction = options.verify_sample;
    verifier = std::make_unique<ShadowVerifier>(verifier_options, *registry);
  }
  service = std::make_unique<IkService>(
      IkService::Options{.batch_limits = BatchLimitsOf(options),
                         .calls = &calls},
      *metrics, *pool, verifier.get());
}

absl::StatusOr<int> IkdServer::State::StartGrpc(
    const ServerOptions& options, TlsMode tls_mode,
    const std::shared_ptr<grpc::ServerCredentials>& credentials,
    std::size_t threads) {
  // ikd's own health service (server/service/health_service.h), under the
  // standard name.
  grpc::EnableDefaultHealthCheckService(false);
  health = std::make_unique<HealthService>(
      std::vector<std::string>{"", kServiceName}, &calls);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int selected_port = 0;
  if (tls_mode == TlsMode::kOff) {
    absl::StatusOr<std::unique_ptr<GrpcListener>> listener = GrpcListener::Bind(
        ListenerOptions(options, threads), connections.get());
    if (!listener.ok()) return listener.status();
    grpc_listener = *std::move(listener);
    selected_port = grpc_listener->port();
  } else {
    builder.AddListeningPort(options.listen, credentials, &selected_port);
  }
  ConfigureTransport(TransportOptionsFor(options), &quota, &builder);
  builder.RegisterService(service.get());
  builder.RegisterService(health.get());
  server = builder.BuildAndStart();
  if (server == nullptr || selected_port == 0) {
    return absl::UnavailableError(
        "cannot listen for gRPC on " + options.listen +
        (tls_mode == TlsMode::kOff
             ? " (address in use or invalid)"
             : " (address in use or invalid, or the --tls-cert "
               "/ --tls-key pair is not usable)"));
  }
  if (grpc_listener != nullptr) grpc_listener->Start(server.get());
  return selected_port;
}

absl::Status IkdServer::State::StartGateway(const ServerOptions& options) {
  if (options.http_listen.empty()) return absl::OkStatus();
  HttpGateway::Options gateway_options;
  gateway_options.listen = options.http_listen;
  gateway_options.batch_limits = BatchLimitsOf(options);
  gateway_options.limits = options.http_limits;
  absl::StatusOr<std::unique_ptr<HttpGateway>> started = HttpGateway::Start(
      gateway_options, *metrics, verifier.get(), connections.get());
  if (!started.ok()) return started.status();
  gateway = *std::move(started);
  return absl::OkStatus();
}

IkdServer::IkdServer(std::unique_ptr<State> state) : state_(std::move(state)) {}

IkdServer::~IkdServer() { Shutdown(); }

absl::StatusOr<std::unique_ptr<IkdServer>> IkdServer::Start(
    const ServerOptions& options) {
  if (absl::Status status = CheckServerLimits(options); !status.ok()) {
    return status;
  }
  const absl::StatusOr<TlsMode> tls_mode = TlsModeFor(TlsFilesOf(options));
  if (!tls_mode.ok()) return tls_mode.status();
  const absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      MakeServerCredentials(*tls_mode, TlsFilesOf(options));
  if (!credentials.ok()) return credentials.status();

  auto state = std::make_unique<State>();
  state->grace_period =
      std::chrono::duration<double>(options.grace_period_seconds);
  if (absl::Status status = state->StartMetricsEndpoint(options);
      !status.ok()) {
    return status;
  }
  const std::size_t threads = WorkerThreads(options);
  state->MakeService(options, threads);
  const absl::StatusOr<int> grpc_port =
      state->StartGrpc(options, *tls_mode, *credentials, threads);
  if (!grpc_port.ok()) return grpc_port.status();
  if (absl::Status status = state->StartGateway(options); !status.ok()) {
    if (state->grpc_listener != nullptr) state->grpc_listener->Stop();
    state->server->Shutdown(std::chrono::system_clock::now());
    return status;
  }

  std::unique_ptr<IkdServer> server(new IkdServer(std::move(state)));
  server->grpc_address_ =
      ListenHostAsWritten(options.listen) + ":" + std::to_string(*grpc_port);
  if (server->state_->metrics_endpoint != nullptr) {
    server->metrics_address_ = server->state_->metrics_endpoint->address();
  }
  if (server->state_->gateway != nullptr) {
    server->http_address_ = server->state_->gateway->address();
  }
  server->tls_mode_ = *tls_mode;
  return server;
}

void IkdServer::Shutdown() {
  using Clock = std::chrono::steady_clock;
  if (state_ == nullptr || state_->shut_down) return;
  state_->shut_down = true;
  // Health watchers see the drain first; then new calls are refused with
  // UNAVAILABLE while running ones get the grace period.
  state_->health->SetServing(false);
  if (state_->gateway != nullptr) state_->gateway->SetNotServing();
  state_->service->StartDraining();
  if (state_->gateway != nullptr) state_->gateway->StartDraining();
  const auto give_up =
      Clock::now() +
      std::chrono::duration_cast<Clock::duration>(state_->grace_period);
  // gRPC 1.51 answers a call that arrives once its Shutdown has begun (before
  // the client has seen the GOAWAY) with CANCELLED, which clients do not
  // retry. So the drain lasts until no ik.v1 call is in flight and none has
  // arrived for a while (clients were told UNAVAILABLE), or the deadline.
  std::uint64_t started = state_->calls.started();
  auto quiet_since = Clock::now();
  while (Clock::now() < give_up) {
    const std::uint64_t now_started = state_->calls.started();
    if (now_started != started || state_->metrics->calls_in_flight() > 0) {
      started = now_started;
      quiet_since = Clock::now();
    } else if (Clock::now() - quiet_since >= kDrainQuietTime) {
      break;
    }
    std::this_thread::sleep_for(kDrainPollInterval);
  }
  // Watches have been sent NOT_SERVING and end now; then every call left is
  // one whose answer is still being written. gRPC's Shutdown(deadline) would
  // also wait for clients to close idle connections, so ikd waits for the
  // calls itself and then stops gRPC at once, cancelling what is left.
  state_->health->EndWatches();
  // HTTP calls are answered by now (the drain waited for calls_in_flight);
  // close the gateway's listener and its keep-alive connections.
  if (state_->gateway != nullptr) state_->gateway->Stop();
  while (state_->calls.live() > 0 && Clock::now() < give_up) {
    std::this_thread::sleep_for(kDrainPollInterval);
  }
  if (state_->grpc_listener != nullptr) state_->grpc_listener->Stop();
  state_->server->Shutdown(std::chrono::system_clock::now());
  state_->server->Wait();
  state_->pool.reset();  // runs any batch still queued, then joins
  if (state_->metrics_endpoint != nullptr) state_->metrics_endpoint->Stop();
}

}  // namespace ik::server
