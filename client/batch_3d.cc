// `ik batch3`; see batch_3d.h.
#include "client/batch_3d.h"

#include "client/batch_driver.h"
#include "ik/v1/ik.grpc.pb.h"

namespace ik::client {
namespace {

// Sends targets[begin, end) and writes their rows; Ok or Failure.
CommandResult SolveChunk3(ik::v1::IkService::Stub& stub,
                          const ConnectionOptions& connection,
                          const Batch3CommandOptions& options,
                          const BatchAnswerSelection& columns,
                          const std::vector<Vec3>& targets, std::size_t begin,
                          std::size_t end, std::ostream& out) {
  ik::v1::Solve3BatchRequest request;
  FillSolve3Request(options.limb, &request);
  request.mutable_answer_fields()->Add(options.answer_fields.begin(),
                                       options.answer_fields.end());
  for (std::size_t i = begin; i < end; ++i) {
    request.add_target_x(targets[i].x);
    request.add_target_y(targets[i].y);
    request.add_target_z(targets[i].z);
  }
  grpc::ClientContext context;
  SetDeadline(connection, &context);
  ik::v1::Solve3BatchResponse response;
  const grpc::Status status = stub.Solve3Batch(&context, request, &response);
  if (!status.ok()) {
    return CommandResult::Failure(RpcFailureMessage("Solve3Batch", status));
  }
  const int n = static_cast<int>(end - begin);
  const std::pair<bool, int> arrays[] = {
      {true, response.outcome_size()},
      {columns.elbow, response.elbow_x_size()},
      {columns.elbow, response.elbow_y_size()},
      {columns.elbow, response.elbow_z_size()},
      {columns.end, response.end_x_size()},
      {columns.end, response.end_y_size()},
      {columns.end, response.end_z_size()},
      {columns.angles, response.elbow_angle_size()},
      {columns.miss_distance, response.miss_distance_size()},
      {columns.stretch_factor, response.stretch_factor_size()},
      {columns.soften_distance, response.soften_distance_size()}};
  for (const auto& [asked, size] : arrays) {
    if (asked && size != n) {
      return CommandResult::Failure(
          "Solve3Batch failed: the answer does not hold exactly " +
          std::to_string(n) + " results");
    }
  }
  std::string text;
  for (int i = 0; i < n; ++i) {
    Batch3ResultRow row;
    row.target = targets[begin + static_cast<std::size_t>(i)];
    row.outcome = response.outcome(i);
    if (columns.elbow) {
      row.elbow =
          Vec3{response.elbow_x(i), response.elbow_y(i), response.elbow_z(i)};
    }
    if (columns.end) {
      row.end = Vec3{response.end_x(i), response.end_y(i), response.end_z(i)};
    }
    if (columns.angles) row.elbow_angle = response.elbow_angle(i);
    if (columns.miss_distance) row.miss_distance = response.miss_distance(i);
    if (columns.stretch_factor) row.stretch_factor = response.stretch_factor(i);
    if (columns.soften_distance) {
      row.soften_distance = response.soften_distance(i);
    }
    text += FormatResult3Row(row, options.format);
  }
  out << text;
  return CommandResult::Ok();
}

}  // namespace

CommandResult RunBatch3(const ConnectionOptions& connection,
                        const Batch3CommandOptions& options,
                        std::istream& stdin_stream,
                        std::ostream& stdout_stream) {
  BatchFiles files{options.in_path, options.out_path, options.chunk_size, ""};
  const BatchAnswerSelection columns = BatchColumns(
      options.answer_fields, options.limb.stretch_max_ratio.has_value(),
      options.limb.soften != 0.0);
  if (options.format == BatchFormat::kCsv) {
    files.header = CsvResult3Header(columns);
  }
  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  return RunBatchFiles(
      files, stdin_stream, stdout_stream,
      [&options](std::istream& in) { return ReadTargets3(in, options.format); },
      [&](const std::vector<Vec3>& targets, std::size_t begin, std::size_t end,
          std::ostream& out) {
        return SolveChunk3(*stub, connection, options, columns, targets, begin,
                           end, out);
      });
}

}  // namespace ik::client
