#include "client/batch.h"

#include "client/batch_driver.h"
#include "ik/v1/ik.grpc.pb.h"

namespace ik::client {

BatchAnswerSelection BatchColumns(
    const std::vector<ik::v1::BatchAnswerField>& answer_fields, bool stretch,
    bool soften) {
  google::protobuf::RepeatedField<int> fields(answer_fields.begin(),
                                              answer_fields.end());
  BatchAnswerSelection columns = SelectBatchAnswer(fields);
  columns.stretch_factor &= stretch;
  columns.soften_distance &= soften;
  return columns;
}

namespace {

// Sends targets[begin, end) and writes their rows; Ok or Failure.
CommandResult SolveChunk(ik::v1::IkService::Stub& stub,
                         const ConnectionOptions& connection,
                         const BatchCommandOptions& options,
                         const BatchAnswerSelection& columns,
                         const std::vector<Point2>& targets, std::size_t begin,
                         std::size_t end, std::ostream& out) {
  ik::v1::SolveBatchRequest request;
  FillLimb(options.limb, request.mutable_limb());
  request.set_bend(options.limb.bend);
  request.set_tolerance(options.limb.tolerance);
  FillReachShaping(options.reach_shaping, &request);
  request.mutable_answer_fields()->Add(options.answer_fields.begin(),
                                       options.answer_fields.end());
  request.mutable_target_x()->Reserve(static_cast<int>(end - begin));
  request.mutable_target_y()->Reserve(static_cast<int>(end - begin));
  for (std::size_t i = begin; i < end; ++i) {
    request.add_target_x(targets[i].x);
    request.add_target_y(targets[i].y);
  }

  grpc::ClientContext context;
  SetDeadline(connection, &context);
  ik::v1::SolveBatchResponse response;
  const grpc::Status status = stub.SolveBatch(&context, request, &response);
  if (!status.ok()) {
    return CommandResult::Failure(RpcFailureMessage("SolveBatch", status));
  }
  const int n = static_cast<int>(end - begin);
  const auto holds = [n](bool asked, int size) { return !asked || size == n; };
  if (response.outcome_size() != n ||
      !holds(columns.angles, response.shoulder_angle_size()) ||
      !holds(columns.angles, response.elbow_angle_size()) ||
      !holds(columns.miss_distance, response.miss_distance_size()) ||
      !holds(columns.end, response.end_x_size()) ||
      !holds(columns.end, response.end_y_size()) ||
      !holds(columns.stretch_factor, response.stretch_factor_size()) ||
      !holds(columns.soften_distance, response.soften_distance_size())) {
    return CommandResult::Failure(
        "SolveBatch failed: the answer does not hold exactly " +
        std::to_string(n) + " results");
  }

  std::string text;
  for (int i = 0; i < n; ++i) {
    BatchResultRow row;
    row.target = targets[begin + static_cast<std::size_t>(i)];
    row.outcome = response.outcome(i);
    if (columns.angles) {
      row.shoulder_angle = response.shoulder_angle(i);
      row.elbow_angle = response.elbow_angle(i);
    }
    if (columns.miss_distance) row.miss_distance = response.miss_distance(i);
    if (columns.end) {
      row.end_x = response.end_x(i);
      row.end_y = response.end_y(i);
    }
    if (columns.stretch_factor) row.stretch_factor = response.stretch_factor(i);
    if (columns.soften_distance) {
      row.soften_distance = response.soften_distance(i);
    }
    text += FormatResultRow(row, options.format);
  }
  out << text;
  return CommandResult::Ok();
}

}  // namespace

CommandResult RunBatch(const ConnectionOptions& connection,
                       const BatchCommandOptions& options,
                       std::istream& stdin_stream,
                       std::ostream& stdout_stream) {
  BatchFiles files{options.in_path, options.out_path, options.chunk_size, ""};
  const BatchAnswerSelection columns =
      BatchColumns(options.answer_fields, options.reach_shaping.stretch,
                   options.reach_shaping.soften != 0.0);
  if (options.format == BatchFormat::kCsv) {
    files.header = CsvResultHeader(columns);
  }
  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  return RunBatchFiles(
      files, stdin_stream, stdout_stream,
      [&options](std::istream& in) { return ReadTargets(in, options.format); },
      [&](const std::vector<Point2>& targets, std::size_t begin,
          std::size_t end, std::ostream& out) {
        return SolveChunk(*stub, connection, options, columns, targets, begin,
                          end, out);
      });
}

}  // namespace ik::client
