// The gRPC answer source: a live ikd asked over its API.
#ifndef IK_VERIFY_SUITE_SERVER_SOURCE_H_
#define IK_VERIFY_SUITE_SERVER_SOURCE_H_

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "verify_suite/answer_source.h"

namespace ik::verify {

// How to reach a live ikd (a client connection, not server configuration).
struct ServerConnection {
  std::string address;  // host:port
  // Time to wait for the first connection; UNAVAILABLE after it.
  std::chrono::seconds connect_timeout{5};
  // Deadline of each RPC (of the whole stream for SolveStream).
  std::chrono::seconds rpc_deadline{60};
  // Targets per SolveBatch call (<= the server's --max-batch).
  std::size_t batch_size = 1000;
  // Concurrent unary Solve calls.
  int solve_threads = 4;
};
// A live server over gRPC: Solve, SolveBatch and SolveStream paths for planar
// cases (SolveBatch without limits/stretch/soften), Solve3 and Solve3Stream
// for spatial ones, SolveJoints and SolveJointsBatch for joint frames (a
// server that answers those UNIMPLEMENTED has them reported as skipped
// paths, not failures).
// UNAVAILABLE when it cannot connect within connection.connect_timeout.
absl::StatusOr<std::unique_ptr<AnswerSource>> ConnectToServer(
    const ServerConnection& connection);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_SERVER_SOURCE_H_
