#include "client/channel.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>

namespace ik::client {
namespace {

// Reads the PEM file `path` given to `flag` into `pem`; returns the error.
std::string ReadPemFile(std::string_view flag, const std::string& path,
                        std::string* pem) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) {
    return std::string(flag) + ": cannot read '" + path +
           "': " + std::strerror(errno);
  }
  *pem = text.str();
  if (pem->find("-----BEGIN ") == std::string::npos) {
    return std::string(flag) + ": '" + path +
           "' holds no PEM block (-----BEGIN ...)";
  }
  return "";
}

}  // namespace

absl::StatusOr<TlsOptions> LoadTlsOptions(const TlsFlags& flags) {
  TlsOptions tls;
  tls.enabled = flags.tls || !flags.ca.empty() || !flags.cert.empty() ||
                !flags.key.empty() || !flags.server_name.empty();
  if (!tls.enabled) return tls;
  if (flags.cert.empty() != flags.key.empty()) {
    return absl::InvalidArgumentError(
        flags.cert.empty()
            ? "--tls-key '" + flags.key + "' given without --tls-cert"
            : "--tls-cert '" + flags.cert + "' given without --tls-key");
  }
  const struct {
    std::string_view flag;
    const std::string& path;
    std::string* pem;
  } files[] = {{"--tls-ca", flags.ca, &tls.ca_pem},
               {"--tls-cert", flags.cert, &tls.cert_pem},
               {"--tls-key", flags.key, &tls.key_pem}};
  for (const auto& file : files) {
    if (file.path.empty()) continue;
    if (std::string error = ReadPemFile(file.flag, file.path, file.pem);
        !error.empty()) {
      return absl::InvalidArgumentError(std::move(error));
    }
  }
  tls.server_name = flags.server_name;
  return tls;
}

std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionOptions& options) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (options.tls.enabled) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = options.tls.ca_pem;
    ssl.pem_cert_chain = options.tls.cert_pem;
    ssl.pem_private_key = options.tls.key_pem;
    credentials = grpc::SslCredentials(ssl);
    if (!options.tls.server_name.empty()) {
      args.SetSslTargetNameOverride(options.tls.server_name);
    }
  } else {
    credentials = grpc::InsecureChannelCredentials();
  }
  if (options.load_balancing == LoadBalancing::kRoundRobin) {
    // The default service config; a resolver's own config would replace it.
    constexpr char kRoundRobin[] =
        R"({"loadBalancingConfig":[{"round_robin":{}}]})";
    args.SetServiceConfigJSON(kRoundRobin);
  }
  return grpc::CreateCustomChannel(options.server, credentials, args);
}

void SetDeadline(const ConnectionOptions& options,
                 grpc::ClientContext* context) {
  const auto timeout =
      std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::duration<double>(options.timeout_seconds));
  context->set_deadline(std::chrono::system_clock::now() + timeout);
}

std::string StatusCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "CODE_" + std::to_string(static_cast<int>(code));
  }
}

std::string RpcFailureMessage(std::string_view rpc,
                              const grpc::Status& status) {
  std::string message(rpc);
  message += " failed: ";
  message += StatusCodeName(status.error_code());
  message += ": ";
  message += status.error_message();
  // Keep it to one line whatever the server sent.
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return message;
}

}  // namespace ik::client
