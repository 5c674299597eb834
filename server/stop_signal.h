// Waiting for SIGINT/SIGTERM in a process whose libraries start threads of
// their own (gRPC, civetweb), possibly before main() could block signals.
#ifndef IK_SERVER_STOP_SIGNAL_H_
#define IK_SERVER_STOP_SIGNAL_H_

namespace ik::server {

// Installs handlers for SIGINT and SIGTERM. Call once, early in main(); until
// then the default action (terminate) applies.
void InstallStopSignalHandlers();

// Blocks until SIGINT or SIGTERM arrives (on any thread) and returns its
// number. A signal that arrived before the call is not lost.
int WaitForStopSignal();

}  // namespace ik::server

#endif  // IK_SERVER_STOP_SIGNAL_H_
