#include "client/health.h"

#include "grpc/health/v1/health.grpc.pb.h"

namespace ik::client {

CommandResult RunHealth(const ConnectionOptions& connection,
                        const HealthCommandOptions& options,
                        std::ostream& out) {
  using grpc::health::v1::HealthCheckResponse;
  const auto stub = grpc::health::v1::Health::NewStub(MakeChannel(connection));
  grpc::ClientContext context;
  SetDeadline(connection, &context);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(options.service);
  HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);

  if (status.error_code() == grpc::StatusCode::NOT_FOUND) {
    out << HealthCheckResponse::ServingStatus_Name(
               HealthCheckResponse::SERVICE_UNKNOWN)
        << "\n";
    return {
        ExitCode::kNotServing,
        "Health.Check: service '" + options.service +
            "' is unknown to the server: NOT_FOUND: " + status.error_message()};
  }
  if (!status.ok()) {
    return CommandResult::Failure(RpcFailureMessage("Health.Check", status));
  }
  out << HealthCheckResponse::ServingStatus_Name(response.status()) << "\n";
  out.flush();
  if (response.status() != HealthCheckResponse::SERVING) {
    return {ExitCode::kNotServing, ""};
  }
  return CommandResult::Ok();
}

}  // namespace ik::client
