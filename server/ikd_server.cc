// ikd's wiring: gRPC server, worker pool, metrics exposer.
#include "server/ikd_server.h"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/resource_quota.h"
#include "grpcpp/security/server_credentials.h"
#include "prometheus/registry.h"
#include "server/call_tracker.h"
#include "server/connection_limiter.h"
#include "server/grpc_listener.h"
#include "server/http_gateway.h"
#include "server/ik_service.h"
#include "server/metrics_endpoint.h"
#include "server/service_metrics.h"
#include "server/shadow_verifier.h"
#include "server/worker_pool.h"

namespace ik::server {
namespace {

// Two packed doubles per target.
constexpr std::size_t kBytesPerTarget = 2 * sizeof(double);
// Five packed doubles and one packed outcome enum (values < 128, so one byte).
constexpr std::size_t kResponseBytesPerTarget = 5 * sizeof(double) + 1;
// Limb, bend, tolerance, field tags and gRPC framing.
constexpr std::size_t kMessageHeadroomBytes = 64 * 1024;
// Queued large batches per worker before RESOURCE_EXHAUSTED.
constexpr std::size_t kQueuedBatchesPerWorker = 4;

constexpr char kServiceName[] = "ik.v1.IkService";

constexpr std::chrono::milliseconds kDrainPollInterval{5};
// The drain ends once nothing is in flight and no call has arrived for this
// long (or at the grace deadline).
constexpr std::chrono::milliseconds kDrainQuietTime{100};

// Only the sync-API service (reflection) draws threads from the resource
// quota; the callback services run on gRPC's own event-engine threads.
constexpr int kMaxSyncThreads = 8;
// Client pings closer together than this while ikd sends nothing count as
// strikes; past kMaxPingStrikes the connection gets GOAWAY too_many_pings.
constexpr int kMinClientPingIntervalMs = 10'000;
constexpr int kMaxPingStrikes = 2;

// "host" part of "host:port" (IPv6 hosts keep their brackets).
std::string HostOf(const std::string& address) {
  const std::size_t colon = address.rfind(':');
  return colon == std::string::npos ? address : address.substr(0, colon);
}

// Largest time a millisecond channel argument can hold, in seconds.
constexpr double kMaxArgSeconds = INT_MAX / 1000.0;

// `seconds` as a channel argument; 0 becomes `zero_value` (gRPC's "off").
int ArgMilliseconds(double seconds, int zero_value) {
  if (seconds == 0.0) return zero_value;
  return static_cast<int>(
      std::min<double>(std::ceil(seconds * 1000.0), INT_MAX));
}

grpc::Status BadOption(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

grpc::Status CheckSeconds(const char* flag, double seconds, bool zero_ok) {
  if (std::isfinite(seconds) && seconds <= kMaxArgSeconds &&
      (seconds > 0.0 || (zero_ok && seconds == 0.0))) {
    return grpc::Status::OK;
  }
  std::ostringstream message;
  message << flag << " must be " << (zero_ok ? ">= 0" : "> 0")
          << " and at most " << kMaxArgSeconds << " seconds, got " << seconds;
  return BadOption(message.str());
}

// Reads the PEM file `path` given to `flag`; the error names both.
grpc::Status ReadPemFile(const char* flag, const std::string& path,
                         std::string* pem) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return BadOption(std::string("cannot read ") + flag + " file '" + path +
                     "': " + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return BadOption(std::string("cannot read ") + flag + " file '" + path +
                     "': " + std::strerror(errno));
  }
  *pem = text.str();
  if (pem->find("-----BEGIN ") == std::string::npos) {
    return BadOption(std::string(flag) + " file '" + path +
                     "' holds no PEM block (-----BEGIN ...)");
  }
  return grpc::Status::OK;
}

// Plaintext, or TLS from the --tls-* files; `security` gets "off", "tls" or
// "mtls".
grpc::Status MakeServerCredentials(
    const ServerOptions& options,
    std::shared_ptr<grpc::ServerCredentials>* credentials,
    std::string* security) {
  const bool has_cert = !options.tls_cert.empty();
  const bool has_key = !options.tls_key.empty();
  const bool has_ca = !options.tls_client_ca.empty();
  if (has_key && !has_cert) {
    return BadOption("--tls-key '" + options.tls_key +
                     "' given without --tls-cert");
  }
  if (has_cert && !has_key) {
    return BadOption("--tls-cert '" + options.tls_cert +
                     "' given without --tls-key");
  }
  if (has_ca && !has_cert) {
    return BadOption("--tls-client-ca '" + options.tls_client_ca +
                     "' needs --tls-cert and --tls-key (mutual TLS is TLS)");
  }
  if (!has_cert) {
    *credentials = grpc::InsecureServerCredentials();
    *security = "off";
    return grpc::Status::OK;
  }
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  if (auto s = ReadPemFile("--tls-cert", options.tls_cert, &pair.cert_chain);
      !s.ok()) {
    return s;
  }
  if (auto s = ReadPemFile("--tls-key", options.tls_key, &pair.private_key);
      !s.ok()) {
    return s;
  }
  grpc::SslServerCredentialsOptions ssl(
      has_ca ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
             : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  if (has_ca) {
    if (auto s = ReadPemFile("--tls-client-ca", options.tls_client_ca,
                             &ssl.pem_root_certs);
        !s.ok()) {
      return s;
    }
  }
  ssl.pem_key_cert_pairs.push_back(std::move(pair));
  *credentials = grpc::SslServerCredentials(ssl);
  *security = has_ca ? "mtls" : "tls";
  return grpc::Status::OK;
}

grpc::Status CheckLimits(const ServerOptions& options) {
  if (options.max_concurrent_streams < 1 ||
      options.max_concurrent_streams > static_cast<std::uint32_t>(INT_MAX)) {
    return BadOption("--max-concurrent-streams must be in [1, " +
                     std::to_string(INT_MAX) + "], got " +
                     std::to_string(options.max_concurrent_streams));
  }
  if (options.max_memory_mb > MaxMemoryMbLimit()) {
    return BadOption("--max-memory-mb must be at most " +
                     std::to_string(MaxMemoryMbLimit()) + ", got " +
                     std::to_string(options.max_memory_mb));
  }
  // gRPC cancels a stream whose message does not fit the quota, so a smaller
  // quota would refuse every full-size batch.
  const std::size_t request_mb =
      (MaxReceiveMessageBytes(options.max_batch) + (1 << 20) - 1) >> 20;
  if (options.max_memory_mb > 0 && options.max_memory_mb < request_mb) {
    return BadOption(
        "--max-memory-mb " + std::to_string(options.max_memory_mb) +
        " cannot hold one --max-batch request of " +
        std::to_string(options.max_batch) + " targets (" +
        std::to_string(request_mb) + " MiB); raise it or lower --max-batch");
  }
  const struct {
    const char* flag;
    double seconds;
    bool zero_ok;
  } times[] = {
      {"--keepalive-seconds", options.keepalive_seconds, true},
      {"--keepalive-timeout-seconds", options.keepalive_timeout_seconds, false},
      {"--max-connection-idle-seconds", options.max_connection_idle_seconds,
       true},
      {"--max-connection-age-seconds", options.max_connection_age_seconds,
       true},
      {"--grace-period", options.grace_period_seconds, true},
      {"--handshake-timeout-seconds", options.handshake_timeout_seconds, false},
  };
  for (const auto& t : times) {
    if (auto s = CheckSeconds(t.flag, t.seconds, t.zero_ok); !s.ok()) return s;
  }
  return grpc::Status::OK;
}

using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

// grpc.health.v1.Health for ikd. gRPC's default health service never ends a
// Watch itself, so open watches would hold gRPC's Shutdown(deadline) to its
// deadline; this one ends them when the drain is over, letting gRPC's
// shutdown wait only for real calls (answers still being written included).
class HealthService final : public grpc::health::v1::Health::CallbackService {
 public:
  // `services` are known and SERVING; any other name is unknown. Every call
  // is counted in `calls` (borrowed) until gRPC is done with it.
  HealthService(const std::vector<std::string>& services, CallTracker* calls)
      : calls_(calls) {
    for (const std::string& name : services) {
      statuses_[name] = HealthCheckResponse::SERVING;
    }
  }

  // Sets every known service's status and tells their watchers.
  void SetServing(bool serving) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [name, status] : statuses_) {
      status = serving ? HealthCheckResponse::SERVING
                       : HealthCheckResponse::NOT_SERVING;
    }
    for (WatchReactor* watch : watches_)
      watch->Send(StatusLocked(watch->name()));
  }

  // Ends every watch (after what it was sent has been written) with
  // UNAVAILABLE and refuses new ones.
  void EndWatches() {
    std::lock_guard<std::mutex> lock(mutex_);
    ended_ = true;
    for (WatchReactor* watch : watches_) watch->End();
  }

  grpc::ServerUnaryReactor* Check(grpc::CallbackServerContext* context,
                                  const HealthCheckRequest* request,
                                  HealthCheckResponse* response) override {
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

  grpc::ServerWriteReactor<HealthCheckResponse>* Watch(
      grpc::CallbackServerContext* context,
      const HealthCheckRequest* request) override {
    auto* watch = new WatchReactor(this, request->service(), calls_);
    std::lock_guard<std::mutex> lock(mutex_);
    watches_.insert(watch);
    // A watch opened once the drain is over still gets NOT_SERVING first.
    watch->Send(StatusLocked(request->service()));
    if (ended_) watch->End();
    return watch;
  }

 private:
  // Writes the latest status (collapsing changes that come faster than the
  // client reads), one write at a time.
  class WatchReactor final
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

  HealthCheckResponse::ServingStatus StatusLocked(const std::string& name) {
    const auto it = statuses_.find(name);
    return it == statuses_.end() ? HealthCheckResponse::SERVICE_UNKNOWN
                                 : it->second;
  }

  void Forget(WatchReactor* watch) {
    std::lock_guard<std::mutex> lock(mutex_);
    watches_.erase(watch);
  }

  CallTracker* const calls_;
  std::mutex mutex_;
  std::map<std::string, HealthCheckResponse::ServingStatus> statuses_;
  std::set<WatchReactor*> watches_;
  bool ended_ = false;
};

}  // namespace

std::size_t MaxMemoryMbLimit() {
  return std::numeric_limits<std::size_t>::max() >> 20;
}

std::size_t MaxReceiveMessageBytes(std::size_t max_batch) {
  return max_batch * kBytesPerTarget + kMessageHeadroomBytes;
}

std::size_t MaxSendMessageBytes(std::size_t max_batch) {
  return max_batch * kResponseBytesPerTarget + kMessageHeadroomBytes;
}

std::size_t MemoryGuardBytes(std::size_t max_memory_mb, std::size_t max_batch,
                             std::size_t threads) {
  if (max_memory_mb == 0) return 0;
  const std::size_t batch_bytes =
      MaxReceiveMessageBytes(max_batch) + MaxSendMessageBytes(max_batch);
  return ((max_memory_mb + kMemoryGuardAllowanceMb +
           kMemoryGuardSanitizerAllowanceMb)
          << 20) +
         threads * (kQueuedBatchesPerWorker + 1) * batch_bytes;
}

std::size_t MaxBatchLimit() {
  return (static_cast<std::size_t>(INT_MAX) - kMessageHeadroomBytes) /
         std::max(kBytesPerTarget, kResponseBytesPerTarget);
}

struct IkdServer::State {
  std::shared_ptr<prometheus::Registry> registry =
      std::make_shared<prometheus::Registry>();
  std::unique_ptr<ServiceMetrics> metrics;
  std::unique_ptr<WorkerPool> pool;
  // Before `service`, which borrows it; null when --verify-sample is 0.
  std::unique_ptr<ShadowVerifier> verifier;
  std::unique_ptr<IkService> service;
  // Before `server`, so that they outlive the server's last call.
  std::unique_ptr<HealthService> health;
  // Counted by the reactors of `service` and `health`; the drain waits on it.
  CallTracker calls;
  grpc::ResourceQuota quota{"ikd"};
  std::unique_ptr<grpc::Server> server;
  // ik_connections{frontend} and ik_connections_closed_total.
  std::unique_ptr<ConnectionMetrics> connections;
  // Null when --metrics-listen is empty.
  std::unique_ptr<MetricsEndpoint> metrics_endpoint;
  // Plaintext only (null with TLS); after `server`, so it stops first.
  std::unique_ptr<GrpcListener> grpc_listener;
  // Null when --http-listen is empty; borrows metrics and verifier.
  std::unique_ptr<HttpGateway> gateway;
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
  if (Status status = CheckLimits(options); !status.ok()) return status;
  if (Status status = CheckHttpLimits("--http-", options.http_limits);
      !status.ok()) {
    return status;
  }
  if (Status status = CheckHttpLimits("--metrics-", options.metrics_limits);
      !status.ok()) {
    return status;
  }
  if (!(options.verify_sample >= 0.0 && options.verify_sample <= 1.0)) {
    return Status(StatusCode::INVALID_ARGUMENT,
                  "--verify-sample must be in [0, 1], got " +
                      std::to_string(options.verify_sample));
  }
  std::shared_ptr<grpc::ServerCredentials> credentials;
  std::string security;
  if (Status status = MakeServerCredentials(options, &credentials, &security);
      !status.ok()) {
    return status;
  }
  auto state = std::make_unique<State>();
  state->grace_period =
      std::chrono::duration<double>(options.grace_period_seconds);
  state->connections = std::make_unique<ConnectionMetrics>(*state->registry);
  std::string metrics_address;
  if (!options.metrics_listen.empty()) {
    MetricsEndpoint::Options endpoint_options;
    endpoint_options.listen = options.metrics_listen;
    endpoint_options.limits = options.metrics_limits;
    if (Status status = MetricsEndpoint::Start(
            endpoint_options, *state->registry, state->connections.get(),
            &state->metrics_endpoint);
        !status.ok()) {
      return status;
    }
    metrics_address = state->metrics_endpoint->address();
  }
  state->metrics = std::make_unique<ServiceMetrics>(*state->registry);
  const std::size_t threads =
      options.threads > 0
          ? options.threads
          : std::max<std::size_t>(1, std::thread::hardware_concurrency());
  state->pool =
      std::make_unique<WorkerPool>(threads, threads * kQueuedBatchesPerWorker);
  if (options.verify_sample > 0.0) {
    ShadowVerifier::Options verifier_options;
    verifier_options.sample_fraction = options.verify_sample;
    state->verifier =
        std::make_unique<ShadowVerifier>(verifier_options, *state->registry);
  }
  state->service = std::make_unique<IkService>(
      IkService::Options{.max_batch = options.max_batch,
                         .calls = &state->calls},
      *state->metrics, *state->pool, state->verifier.get());

  // ikd's own health service (see HealthService), under the standard name.
  grpc::EnableDefaultHealthCheckService(false);
  state->health = std::make_unique<HealthService>(
      std::vector<std::string>{"", kServiceName}, &state->calls);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int selected_port = 0;
  if (security == "off") {
    // ikd's own listener (server/grpc_listener.h) hands connections over.
    GrpcListener::Options listener_options;
    listener_options.listen = options.listen;
    listener_options.limits = {options.max_connections,
                               options.max_connections_per_client};
    listener_options.handshake_timeout = std::chrono::milliseconds(
        ArgMilliseconds(options.handshake_timeout_seconds, INT_MAX));
    listener_options.shed_above_rss_bytes =
        MemoryGuardBytes(options.max_memory_mb, options.max_batch, threads);
    if (Status status = GrpcListener::Bind(
            listener_options, state->connections.get(), &state->grpc_listener);
        !status.ok()) {
      return status;
    }
    selected_port = state->grpc_listener->port();
  } else {
    builder.AddListeningPort(options.listen, credentials, &selected_port);
  }
  // gRPC sets SO_REUSEPORT by default, which would let a second ikd bind the
  // same port and silently split the traffic; a taken port must be an error.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.SetMaxReceiveMessageSize(
      static_cast<int>(MaxReceiveMessageBytes(options.max_batch)));
  // gRPC's default send limit is unlimited; a bound sized for the largest
  // valid answer turns a bug into RESOURCE_EXHAUSTED instead of a huge write.
  builder.SetMaxSendMessageSize(
      static_cast<int>(MaxSendMessageBytes(options.max_batch)));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS,
                             static_cast<int>(options.max_concurrent_streams));
  if (options.max_memory_mb > 0) {
    state->quota.Resize(options.max_memory_mb << 20);
  }
  state->quota.SetMaxThreads(kMaxSyncThreads);
  builder.SetResourceQuota(state->quota);
  // Keepalive: ping every connection (with or without calls) after
  // --keepalive-seconds of silence, and drop it when the ping goes
  // unanswered, so a vanished client's streams do not stay open. Pings
  // without data are not limited in number, so an idle stream is probed for
  // as long as it lasts (1.51 already exempts keepalive pings from the
  // default limit of two; this keeps it so).
  builder.AddChannelArgument(
      GRPC_ARG_KEEPALIVE_TIME_MS,
      ArgMilliseconds(options.keepalive_seconds, INT_MAX));
  builder.AddChannelArgument(
      GRPC_ARG_KEEPALIVE_TIMEOUT_MS,
      ArgMilliseconds(options.keepalive_timeout_seconds, INT_MAX));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  builder.AddChannelArgument(
      GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
      kMinClientPingIntervalMs);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, kMaxPingStrikes);
  builder.AddChannelArgument(
      GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS,
      ArgMilliseconds(options.handshake_timeout_seconds, INT_MAX));
  if (options.max_connection_idle_seconds > 0) {
    builder.AddChannelArgument(
        GRPC_ARG_MAX_CONNECTION_IDLE_MS,
        ArgMilliseconds(options.max_connection_idle_seconds, INT_MAX));
  }
  if (options.max_connection_age_seconds > 0) {
    builder.AddChannelArgument(
        GRPC_ARG_MAX_CONNECTION_AGE_MS,
        ArgMilliseconds(options.max_connection_age_seconds, INT_MAX));
    builder.AddChannelArgument(
        GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
        ArgMilliseconds(options.grace_period_seconds, 0));
  }
  builder.RegisterService(state->service.get());
  builder.RegisterService(state->health.get());
  state->server = builder.BuildAndStart();
  if (state->server == nullptr || selected_port == 0) {
    return Status(StatusCode::UNAVAILABLE,
                  "cannot listen for gRPC on " + options.listen +
                      (security == "off"
                           ? " (address in use or invalid)"
                           : " (address in use or invalid, or the --tls-cert "
                             "/ --tls-key pair is not usable)"));
  }
  if (state->grpc_listener != nullptr) {
    state->grpc_listener->Start(state->server.get());
  }

  if (!options.http_listen.empty()) {
    HttpGateway::Options gateway_options;
    gateway_options.listen = options.http_listen;
    gateway_options.max_batch = options.max_batch;
    gateway_options.limits = options.http_limits;
    if (Status status = HttpGateway::Start(
            gateway_options, *state->metrics, state->verifier.get(),
            state->connections.get(), &state->gateway);
        !status.ok()) {
      if (state->grpc_listener != nullptr) state->grpc_listener->Stop();
      state->server->Shutdown(std::chrono::system_clock::now());
      return status;
    }
  }

  server->reset(new IkdServer(std::move(state)));
  (*server)->grpc_address_ =
      HostOf(options.listen) + ":" + std::to_string(selected_port);
  (*server)->metrics_address_ = metrics_address;
  if ((*server)->state_->gateway != nullptr) {
    (*server)->http_address_ = (*server)->state_->gateway->address();
  }
  (*server)->security_ = security;
  return Status::OK;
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
