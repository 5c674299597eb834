// `ik solve`; see solve.h.
#include "client/solve.h"

#include "ik/v1/ik.grpc.pb.h"

namespace ik::client {

CommandResult RunSolve(const ConnectionOptions& connection,
                       const SolveCommandOptions& options, std::ostream& out) {
  ik::v1::SolveRequest request;
  FillLimb(options.limb, request.mutable_limb());
  request.mutable_target()->set_x(options.target.x);
  request.mutable_target()->set_y(options.target.y);
  request.set_bend(options.limb.bend);
  request.set_tolerance(options.limb.tolerance);
  request.mutable_reference_direction()->set_x(options.reference_direction.x);
  request.mutable_reference_direction()->set_y(options.reference_direction.y);
  FillReachShaping(options.reach_shaping, &request);

  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  grpc::ClientContext context;
  SetDeadline(connection, &context);
  ik::v1::SolveResponse response;
  const grpc::Status status = stub->Solve(&context, request, &response);
  if (!status.ok()) {
    return CommandResult::Failure(RpcFailureMessage("Solve", status));
  }

  if (options.unit == AngleUnit::kDegrees) ConvertAnglesToDegrees(&response);
  const std::string text =
      options.json
          ? ""
          : FormatSolveText(
                response, options.unit,
                {.stretch_factor = options.reach_shaping.stretch,
                 .soften_distance = options.reach_shaping.soften != 0.0});
  return WriteAnswer(response, options.json, text, out);
}

}  // namespace ik::client
