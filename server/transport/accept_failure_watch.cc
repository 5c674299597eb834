// gRPC's log lines scraped for "Failed accept4"; see accept_failure_watch.h.
#include "server/transport/accept_failure_watch.h"

#include <atomic>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <utility>

#include "grpc/support/log.h"

namespace ik::server {
namespace {

std::mutex accept_failure_mutex;
std::function<void()>* accept_failure_handler = nullptr;
std::atomic<bool> accept_failure_reported{false};

// gRPC's default log line, then the accept-failure check.
void LogAndWatch(gpr_log_func_args* args) {
  const char* file = std::strrchr(args->file, '/');
  std::fprintf(
      stderr, "%s %s:%d] %s\n", gpr_log_severity_string(args->severity),
      file != nullptr ? file + 1 : args->file, args->line, args->message);
  if (std::strncmp(args->message, "Failed accept4", 14) != 0) return;
  ReportAcceptFailure();
}

}  // namespace

void ReportAcceptFailure() {
  if (accept_failure_reported.exchange(true)) return;
  std::lock_guard<std::mutex> lock(accept_failure_mutex);
  if (accept_failure_handler != nullptr) (*accept_failure_handler)();
}

void WatchAcceptFailures(std::function<void()> on_failure) {
  {
    std::lock_guard<std::mutex> lock(accept_failure_mutex);
    delete accept_failure_handler;
    accept_failure_handler = new std::function<void()>(std::move(on_failure));
  }
  gpr_set_log_function(&LogAndWatch);
}

}  // namespace ik::server
