// ikd: the two-bone IK gRPC server. Parses flags, starts the server, waits for
// SIGINT/SIGTERM and shuts down gracefully.
#include <signal.h>

#include <climits>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>

#include "CLI/CLI.hpp"
#include "common/allocator_tuning.h"
#include "common/version.h"
#include "server/ikd_server.h"
#include "server/server_limits.h"
#include "server/service/message_shapes.h"
#include "server/stop_signal.h"
#include "server/transport/accept_failure_watch.h"
#include "server/transport/fd_limit.h"

namespace {

// Accepts `old_name`, the 0.1.0 spelling of a renamed duration flag, as a
// hidden alias for one release: every duration flag now ends in
// -seconds, and installed configurations (/etc/default/ikd, manifests) still
// pass the old names. Binds the same variable with the same check, so the two
// spellings behave alike; --help lists only the new one.
void AddHiddenAlias(CLI::App& app, const std::string& old_name, double& seconds,
                    const CLI::Validator& check) {
  app.add_option(old_name, seconds)->group("")->check(check);
}

// --PREFIX-max-connections ... --PREFIX-write-timeout-seconds for one HTTP
// port.
void AddHttpLimitFlags(CLI::App& app, const std::string& prefix,
                       const std::string& port,
                       ik::server::HttpLimits& limits) {
  app.add_option(
         "--" + prefix + "-max-connections", limits.connections.max_connections,
         "open connections allowed on the " + port +
             " port; more are closed at accept (answered 503 with "
             "Connection: close when their request head comes within 1 s); "
             "0 = no cap")
      ->capture_default_str();
  app.add_option("--" + prefix + "-max-connections-per-client",
                 limits.connections.max_connections_per_client,
                 "the same per client IP address; 0 = no cap")
      ->capture_default_str();
  const struct {
    const char* suffix;
    double* seconds;
    const char* help;
  } timeouts[] = {
      {"-header-timeout", &limits.header_timeout_seconds,
       "seconds from accept (or a later request's first byte) to the end of "
       "the request line and headers; slower connections are closed"},
      {"-body-timeout", &limits.body_timeout_seconds,
       "seconds from the end of the headers to the end of the request body"},
      {"-idle-timeout", &limits.idle_timeout_seconds,
       "seconds a keep-alive connection may wait for its next request"},
      {"-write-timeout", &limits.write_timeout_seconds,
       "seconds to write one answer to a client that reads slowly or not at "
       "all"},
  };
  for (const auto& timeout : timeouts) {
    // 0.1.0 spelled these without the unit: --PREFIX-header-timeout.
    const std::string old_name = "--" + prefix + timeout.suffix;
    app.add_option(old_name + "-seconds", *timeout.seconds, timeout.help)
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    AddHiddenAlias(app, old_name, *timeout.seconds, CLI::PositiveNumber);
  }
}

}  // namespace

int main(int argc, char** argv) {
  ik::TuneAllocatorForLargeMessages();
  // Before any descriptor is opened; the caps' defaults follow from it.
  const std::size_t open_file_limit = ik::server::RaiseOpenFileLimit();
  ik::server::ServerOptions options;
  options.http_listen = "127.0.0.1:8080";
  options.max_connections = ik::server::DefaultMaxConnections(open_file_limit);
  CLI::App app{
      "ikd: analytic two-bone inverse kinematics over gRPC (ik.v1.IkService), "
      "with grpc.health.v1 health checks, server reflection and Prometheus "
      "metrics.\nStops gracefully on SIGINT or SIGTERM (exit 0)."};
  app.set_version_flag("--version", std::string("ikd ") + ik::kVersion);
  app.add_option("--listen", options.listen,
                 "gRPC address host:port; port 0 picks a free port")
      ->capture_default_str();
  app.add_option("--metrics-listen", options.metrics_listen,
                 "Prometheus /metrics address host:port; empty disables")
      ->capture_default_str();
  app.add_option("--http-listen", options.http_listen,
                 "HTTP/JSON gateway (POST /v1/solve, /v1/solve:batch, "
                 "/v1/solve3, /v1/solve3:batch, /v1/solve_joints, "
                 "/v1/solve_joints:batch; GET /healthz) and the playground "
                 "page at /, host:port; empty disables")
      ->capture_default_str();
  using ik::server::EntryCap;
  app.add_option(
         "--max-batch", options.max_batch,
         "largest SolveBatch or Solve3Batch in targets (and SolveJointsBatch "
         "in chains when below --max-chains); larger calls get "
         "RESOURCE_EXHAUSTED (also sizes the message limits: receive " +
             std::to_string(
                 ik::server::LargestRequestBytesPerEntry(EntryCap::kMaxBatch)) +
             " B and send " +
             std::to_string(
                 ik::server::LargestAnswerBytesPerEntry(EntryCap::kMaxBatch)) +
             " B per target, plus " +
             std::to_string(ik::server::kMessageHeadroomBytes / 1024) + " KiB)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, ik::server::MaxBatchLimit()));
  app.add_option(
         "--max-chains", options.max_chains,
         "largest SolveJointsBatch in chains (the smaller of this and "
         "--max-batch binds); larger calls get RESOURCE_EXHAUSTED (also "
         "sizes the message limits: receive " +
             std::to_string(ik::server::LargestRequestBytesPerEntry(
                 EntryCap::kMaxChains)) +
             " B and send " +
             std::to_string(
                 ik::server::LargestAnswerBytesPerEntry(EntryCap::kMaxChains)) +
             " B per chain)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, ik::server::MaxChainsLimit()));
  app.add_option("--threads", options.threads,
                 "worker threads for large batches; 0 = one per core")
      ->capture_default_str();
  app.add_option("--grace-period-seconds", options.grace_period_seconds,
                 "seconds in-flight calls get to finish at shutdown (and "
                 "open calls on a connection past "
                 "--max-connection-age-seconds)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  AddHiddenAlias(app, "--grace-period", options.grace_period_seconds,
                 CLI::NonNegativeNumber);
  app.add_option("--verify-sample", options.verify_sample,
                 "fraction of answers re-checked in the background by the "
                 "independent Ceres verifier (0 = off); results in "
                 "ik_verifications_total, failures logged with the whole case")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  // Limits and hardening: docs/operations.md "Limits and hardening" has the
  // details.
  app.add_option("--max-concurrent-streams", options.max_concurrent_streams,
                 "calls one client connection may have open at once (HTTP/2 "
                 "streams); gRPC clients queue the rest")
      ->capture_default_str()
      ->check(CLI::Range(1, INT_MAX));
  app.add_option("--max-memory-mb", options.max_memory_mb,
                 "MiB gRPC may hold for connection and incoming-message "
                 "buffers (resource quota); under pressure it cancels calls "
                 "(RESOURCE_EXHAUSTED) and closes connections (UNAVAILABLE); "
                 "must hold the largest batch request; 0 = no quota; with "
                 "plaintext ikd also disconnects the busiest gRPC clients "
                 "while its RSS is above this + 32 MiB + the worker pool's "
                 "batches")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{0}, ik::server::MaxMemoryMbLimit()));
  app.add_option("--max-connections", options.max_connections,
                 "plaintext gRPC connections open at once; more are closed at "
                 "accept; the default is (open-file limit - max(64, limit/4)) "
                 "/ 2, at most 4096 (each connection holds two descriptors); "
                 "0 = no cap; not applied with TLS")
      ->capture_default_str();
  app.add_option("--max-connections-per-client",
                 options.max_connections_per_client,
                 "plaintext gRPC connections open at once from one client IP "
                 "address (a gRPC client needs one per channel; a proxy or "
                 "NAT in front concentrates many clients on one address); "
                 "0 = no cap")
      ->capture_default_str();
  app.add_option("--handshake-timeout-seconds",
                 options.handshake_timeout_seconds,
                 "close a connection that has not sent its HTTP/2 preface "
                 "and SETTINGS (and finished TLS) within this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--keepalive-seconds", options.keepalive_seconds,
                 "ping a connection after this many seconds without activity; "
                 "0 = never")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--keepalive-timeout-seconds",
                 options.keepalive_timeout_seconds,
                 "close the connection (cancelling its calls) when a ping is "
                 "unanswered this long; keep it above 5 (idle gRPC C++ "
                 "clients read their connection only every 5 s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-connection-idle-seconds",
                 options.max_connection_idle_seconds,
                 "close a connection with no call open for this long (clients "
                 "reconnect when needed); 0 = never")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-connection-age-seconds",
                 options.max_connection_age_seconds,
                 "ask clients to reconnect after this long; calls still open "
                 "--grace-period-seconds later are cancelled; 0 = never")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  AddHttpLimitFlags(app, "http", "HTTP gateway", options.http_limits);
  AddHttpLimitFlags(app, "metrics", "/metrics", options.metrics_limits);
  app.add_option("--tls-cert", options.tls_cert,
                 "PEM certificate chain: serve TLS instead of plaintext "
                 "(needs --tls-key)")
      ->type_name("FILE");
  app.add_option("--tls-key", options.tls_key, "PEM private key of --tls-cert")
      ->type_name("FILE");
  app.add_option("--tls-client-ca", options.tls_client_ca,
                 "PEM CA certificates: require every client to present a "
                 "certificate they signed (mutual TLS; needs --tls-cert)")
      ->type_name("FILE");
  CLI11_PARSE(app, argc, argv);

  ik::server::InstallStopSignalHandlers();
  // A listener that can no longer accept (gRPC 1.51's own, for TLS, after
  // any accept4 error; ikd's, when its socket breaks): stop, so that the
  // supervisor restarts ikd.
  ik::server::WatchAcceptFailures(ik::server::RequestFailureStop);

  absl::StatusOr<std::unique_ptr<ik::server::IkdServer>> started =
      ik::server::IkdServer::Start(options);
  if (!started.ok()) {
    std::fprintf(stderr, "ikd: %s\n",
                 std::string(started.status().message()).c_str());
    return 1;
  }
  const std::unique_ptr<ik::server::IkdServer> server = *std::move(started);
  std::fprintf(
      stderr, "ikd listening grpc=%s metrics=%s tls=%s http=%s nofile=%zu\n",
      server->grpc_address().c_str(),
      server->metrics_address().empty() ? "off"
                                        : server->metrics_address().c_str(),
      std::string(ik::server::TlsModeName(server->tls_mode())).c_str(),
      server->http_address().empty() ? "off" : server->http_address().c_str(),
      open_file_limit);
  std::fflush(stderr);

  const int signal_number = ik::server::WaitForStopSignal();
  if (signal_number == ik::server::kFailureStop) {
    std::fprintf(stderr,
                 "ikd: the gRPC listener stopped accepting connections; "
                 "serving NOT_SERVING and exiting 1 for a restart\n");
    server->Shutdown();
    return 1;
  }
  std::fprintf(stderr, "ikd: %s received, draining (grace period %gs)\n",
               signal_number == SIGINT ? "SIGINT" : "SIGTERM",
               options.grace_period_seconds);
  server->Shutdown();
  std::fprintf(stderr, "ikd: stopped\n");
  return 0;
}
