// `ik solve3`; see solve_3d.h.
#include "client/solve_3d.h"

#include "client/format.h"
#include "ik/v1/ik.grpc.pb.h"

namespace ik::client {
namespace {

std::string FormatVec3(const ik::v1::Vec3& v) {
  return "(" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " +
         FormatNumber(v.z()) + ")";
}

}  // namespace

std::string FormatSolve3Text(const ik::v1::Solve3Response& response) {
  std::string out =
      "outcome:          " + OutcomeName(response.outcome()) + "\n";
  out += "elbow:            " + FormatVec3(response.elbow()) + "\n";
  out += "end:              " + FormatVec3(response.end()) + "\n";
  out += "elbow_angle:      " + FormatNumber(response.elbow_angle()) + " rad\n";
  out += "bend_normal:      " + FormatVec3(response.bend_normal()) + "\n";
  out += "miss_distance:    " + FormatNumber(response.miss_distance()) + "\n";
  out += "stretch_factor:   " + FormatNumber(response.stretch_factor()) + "\n";
  out += "soften_distance:  " + FormatNumber(response.soften_distance()) + "\n";
  return out;
}

CommandResult RunSolve3(const ConnectionOptions& connection,
                        const Solve3CommandOptions& options,
                        std::ostream& out) {
  ik::v1::Solve3Request request;
  FillSolve3Request(options.limb, &request);
  SetVec3(options.target, request.mutable_target());

  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  grpc::ClientContext context;
  SetDeadline(connection, &context);
  ik::v1::Solve3Response response;
  const grpc::Status status = stub->Solve3(&context, request, &response);
  if (!status.ok()) {
    return CommandResult::Failure(RpcFailureMessage("Solve3", status));
  }
  return WriteAnswer(response, options.json,
                     options.json ? "" : FormatSolve3Text(response), out);
}

}  // namespace ik::client
