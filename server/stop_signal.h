// Waiting for SIGINT/SIGTERM in a process whose libraries start threads of
// their own (gRPC, the HTTP server), possibly before main() could block
// signals.
#ifndef IK_SERVER_STOP_SIGNAL_H_
#define IK_SERVER_STOP_SIGNAL_H_

namespace ik::server {

// Installs handlers for SIGINT and SIGTERM. Call once, early in main(); until
// then the default action (terminate) applies.
void InstallStopSignalHandlers();

// Blocks until SIGINT or SIGTERM arrives (on any thread) and returns its
// number, or kFailureStop after RequestFailureStop. A signal that arrived
// before the call is not lost.
int WaitForStopSignal();

// What WaitForStopSignal returns after RequestFailureStop (no signal is 0).
inline constexpr int kFailureStop = 0;

// Wakes WaitForStopSignal for a failure ikd cannot recover from in process
// (it then stops and exits non-zero, for its supervisor to restart it).
// Async-signal-safe; callable from any thread.
void RequestFailureStop();

}  // namespace ik::server

#endif  // IK_SERVER_STOP_SIGNAL_H_
