// How `ik` reaches the server: connection options, the one place a channel is
// created, per-call deadlines and the one-line RPC failure message.
#ifndef IK_CLIENT_CHANNEL_H_
#define IK_CLIENT_CHANNEL_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <string_view>

namespace ik::client {

// Everything needed to open a channel and bound a call. Transport security
// (e.g. --tls-ca/--tls-cert/--tls-key) belongs here too, read by MakeChannel.
struct ConnectionOptions {
  std::string server = "127.0.0.1:50051";  // host:port
  double timeout_seconds = 10.0;           // Per call; finite and > 0.
};

// Creates a channel to `options.server` with an unlimited receive message
// size (large SolveBatch answers fit). Never fails: connection problems show
// up as UNAVAILABLE on the first call.
std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionOptions& options);

// Sets `context`'s deadline to now + options.timeout_seconds.
void SetDeadline(const ConnectionOptions& options,
                 grpc::ClientContext* context);

// The canonical name of a status code, e.g. "INVALID_ARGUMENT"; "CODE_<n>"
// for a value outside the known set.
std::string StatusCodeName(grpc::StatusCode code);

// The one-line failure text (without "ik: "), e.g.
// "Solve failed: INVALID_ARGUMENT: limb.upper_length must be ...".
std::string RpcFailureMessage(std::string_view rpc, const grpc::Status& status);

}  // namespace ik::client

#endif  // IK_CLIENT_CHANNEL_H_
