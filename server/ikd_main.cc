// ikd: the two-bone IK gRPC server. Parses flags, starts the server, waits for
// SIGINT/SIGTERM and shuts down gracefully.
#include <signal.h>

#include <cstdio>
#include <memory>
#include <string>

#include "CLI/CLI.hpp"
#include "server/ikd_server.h"
#include "server/stop_signal.h"

int main(int argc, char** argv) {
  ik::server::ServerOptions options;
  CLI::App app{
      "ikd: analytic two-bone inverse kinematics over gRPC (ik.v1.IkService), "
      "with grpc.health.v1 health checks, server reflection and Prometheus "
      "metrics.\nStops gracefully on SIGINT or SIGTERM (exit 0)."};
  app.add_option("--listen", options.listen,
                 "gRPC address host:port; port 0 picks a free port")
      ->capture_default_str();
  app.add_option("--metrics-listen", options.metrics_listen,
                 "Prometheus /metrics address host:port; empty disables")
      ->capture_default_str();
  app.add_option("--max-batch", options.max_batch,
                 "largest SolveBatch in targets; larger calls get "
                 "RESOURCE_EXHAUSTED (also sizes the receive-message limit)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, ik::server::MaxBatchLimit()));
  app.add_option("--threads", options.threads,
                 "worker threads for large batches; 0 = one per core")
      ->capture_default_str();
  app.add_option("--grace-period", options.grace_period_seconds,
                 "seconds in-flight calls get to finish at shutdown")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  ik::server::InstallStopSignalHandlers();

  std::unique_ptr<ik::server::IkdServer> server;
  const grpc::Status status = ik::server::IkdServer::Start(options, &server);
  if (!status.ok()) {
    std::fprintf(stderr, "ikd: %s\n", status.error_message().c_str());
    return 1;
  }
  std::fprintf(stderr, "ikd listening grpc=%s metrics=%s\n",
               server->grpc_address().c_str(),
               server->metrics_address().empty()
                   ? "off"
                   : server->metrics_address().c_str());
  std::fflush(stderr);

  const int signal_number = ik::server::WaitForStopSignal();
  std::fprintf(stderr, "ikd: %s received, draining (grace period %gs)\n",
               signal_number == SIGINT ? "SIGINT" : "SIGTERM",
               options.grace_period_seconds);
  server->Shutdown();
  std::fprintf(stderr, "ikd: stopped\n");
  return 0;
}
