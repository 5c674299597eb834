// Whether a gRPC port has stopped accepting for good, so that ikd can exit
// for a restart instead of serving nothing. gRPC 1.51's own TCP server (the
// TLS port) logs "Failed accept4: ..." and never accepts on that socket
// again; ikd's plaintext listener (grpc_listener.h) reports a listening
// socket that broke.
#ifndef IK_SERVER_ACCEPT_FAILURE_WATCH_H_
#define IK_SERVER_ACCEPT_FAILURE_WATCH_H_

#include <functional>

namespace ik::server {

// Calls `on_failure` once, from the failing listener's thread, when a gRPC
// listener stops accepting for good (either way above). `on_failure` must
// not block (RequestFailureStop in server/stop_signal.h only writes a byte).
// Installs gRPC's process-wide log function, which still writes every gRPC
// log line to stderr; call once, before starting the server.
void WatchAcceptFailures(std::function<void()> on_failure);

// Reports a listening socket that will never accept again: runs the handler
// of WatchAcceptFailures, once per process (later reports do nothing).
void ReportAcceptFailure();

}  // namespace ik::server

#endif  // IK_SERVER_ACCEPT_FAILURE_WATCH_H_
