// `ik solve3` and `ik batch --3d`; see solve3.h.
#include "client/solve3.h"

#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "client/batch_driver.h"
#include "client/format.h"
#include "client/options.h"
#include "ik/v1/ik.grpc.pb.h"

namespace ik::client {
namespace {

constexpr std::size_t kMaxQuoted = 80;

void SetVec3(const Point3& p, ik::v1::Vec3* out) {
  out->set_x(p.x);
  out->set_y(p.y);
  out->set_z(p.z);
}

std::string FormatVec3(const ik::v1::Vec3& v) {
  return "(" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " +
         FormatNumber(v.z()) + ")";
}

void FillLimb3(const Limb3Options& options, ik::v1::Limb3* limb) {
  SetVec3(options.root, limb->mutable_root());
  limb->set_upper_length(options.upper_length);
  limb->set_lower_length(options.lower_length);
}

void FillStretch(const Limb3Options& options, ik::v1::Stretch* stretch) {
  if (!options.stretch_max_ratio) return;
  stretch->set_enabled(true);
  stretch->set_max_ratio(*options.stretch_max_ratio);
}

std::string LineError(std::size_t line, const std::string& what) {
  return "line " + std::to_string(line) + ": " + what;
}

bool NextLine(std::istream& in, std::string* line) {
  if (!std::getline(in, *line)) return false;
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return true;
}

// Splits `text` at commas.
std::vector<std::string_view> Fields(std::string_view text) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    fields.push_back(text.substr(begin, comma - begin));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return fields;
}

ParseResult<std::vector<Point3>> ReadCsv3(std::istream& in) {
  using Result = ParseResult<std::vector<Point3>>;
  std::vector<Point3> targets;
  std::string line;
  std::size_t number = 0;
  bool have_header = false;
  while (NextLine(in, &line)) {
    ++number;
    std::string_view text = line;
    if (number == 1 && text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    if (Trim(text).empty()) continue;
    const std::vector<std::string_view> fields = Fields(text);
    if (!have_header) {
      if (fields.size() != 3 || Trim(fields[0]) != "x" ||
          Trim(fields[1]) != "y" || Trim(fields[2]) != "z") {
        return Result::Error(LineError(
            number,
            "expected the header row x,y,z, got " + Quoted(text, kMaxQuoted)));
      }
      have_header = true;
      continue;
    }
    if (fields.size() != 3) {
      return Result::Error(LineError(
          number,
          "expected three values x,y,z, got " + Quoted(text, kMaxQuoted)));
    }
    Point3 target;
    double* values[] = {&target.x, &target.y, &target.z};
    const char* names[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      const ParseResult<double> parsed = ParseFiniteNumber(names[i], fields[i]);
      if (!parsed.ok()) {
        return Result::Error(
            LineError(number, std::string("bad ") + names[i] + " value " +
                                  Quoted(fields[i], kMaxQuoted) +
                                  " (expected a finite number)"));
      }
      *values[i] = parsed.value;
    }
    targets.push_back(target);
  }
  if (in.bad()) return Result::Error("reading failed");
  if (!have_header) {
    return Result::Error(LineError(
        number + 1, "expected the header row x,y,z, got end of input"));
  }
  return {std::move(targets)};
}

ParseResult<std::vector<Point3>> ReadJsonl3(std::istream& in) {
  using Result = ParseResult<std::vector<Point3>>;
  std::vector<Point3> targets;
  std::string line;
  std::size_t number = 0;
  while (NextLine(in, &line)) {
    ++number;
    if (Trim(line).empty()) continue;
    const nlohmann::json object =
        nlohmann::json::parse(line, /*cb=*/nullptr, /*allow_exceptions=*/false);
    if (!object.is_object()) {
      return Result::Error(LineError(
          number, "expected a JSON object {\"x\":..,\"y\":..,\"z\":..}, got " +
                      Quoted(Trim(line), kMaxQuoted)));
    }
    Point3 target;
    double* values[] = {&target.x, &target.y, &target.z};
    const char* names[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      const auto it = object.find(names[i]);
      std::string error;
      if (it == object.end()) {
        error = std::string("missing \"") + names[i] + "\"";
      } else if (!it->is_number() || !std::isfinite(it->get<double>())) {
        error = std::string("bad ") + names[i] + " value " +
                Quoted(it->dump(), kMaxQuoted) + " (expected a finite number)";
      }
      if (!error.empty()) {
        return Result::Error(
            LineError(number, error + " in " + Quoted(line, kMaxQuoted)));
      }
      *values[i] = it->get<double>();
    }
    targets.push_back(target);
  }
  if (in.bad()) return Result::Error("reading failed");
  return {std::move(targets)};
}

CommandResult SolveChunk3(ik::v1::IkService::Stub& stub,
                          const ConnectionOptions& connection,
                          const Batch3Options& options,
                          const std::vector<Point3>& targets, std::size_t begin,
                          std::size_t end, std::ostream& out) {
  ik::v1::Solve3BatchRequest request;
  FillLimb3(options.limb, request.mutable_limb());
  SetVec3(options.limb.pole, request.mutable_pole());
  request.set_tolerance(options.limb.tolerance);
  FillStretch(options.limb, request.mutable_stretch());
  request.set_soften(options.limb.soften);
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
  for (int size :
       {response.outcome_size(), response.elbow_x_size(),
        response.elbow_y_size(), response.elbow_z_size(), response.end_x_size(),
        response.end_y_size(), response.end_z_size(),
        response.elbow_angle_size(), response.miss_distance_size()}) {
    if (size != n) {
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
    row.elbow = {response.elbow_x(i), response.elbow_y(i), response.elbow_z(i)};
    row.end = {response.end_x(i), response.end_y(i), response.end_z(i)};
    row.elbow_angle = response.elbow_angle(i);
    row.miss_distance = response.miss_distance(i);
    if (response.stretch_factor_size() == n) {
      row.stretch_factor = response.stretch_factor(i);
    }
    if (response.soften_distance_size() == n) {
      row.soften_distance = response.soften_distance(i);
    }
    text += FormatResult3Row(row, options.format);
  }
  out << text;
  return CommandResult::Ok();
}

}  // namespace

ParseResult<Point3> ParsePoint3(std::string_view flag, std::string_view text) {
  const std::vector<std::string_view> fields = Fields(text);
  Point3 point;
  bool ok = fields.size() == 3;
  double* values[] = {&point.x, &point.y, &point.z};
  for (std::size_t i = 0; ok && i < 3; ++i) {
    const ParseResult<double> parsed = ParseFiniteNumber(flag, fields[i]);
    ok = parsed.ok();
    *values[i] = parsed.value;
  }
  if (!ok) {
    return ParseResult<Point3>::Error(
        std::string(flag) + ": expected x,y,z (three finite numbers), got " +
        Quoted(text));
  }
  return {point};
}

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
                        const Solve3Options& options, std::ostream& out) {
  ik::v1::Solve3Request request;
  FillLimb3(options.limb, request.mutable_limb());
  SetVec3(options.target, request.mutable_target());
  SetVec3(options.limb.pole, request.mutable_pole());
  request.set_tolerance(options.limb.tolerance);
  FillStretch(options.limb, request.mutable_stretch());
  request.set_soften(options.limb.soften);

  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  grpc::ClientContext context;
  SetDeadline(connection, &context);
  ik::v1::Solve3Response response;
  const grpc::Status status = stub->Solve3(&context, request, &response);
  if (!status.ok()) {
    return CommandResult::Failure(RpcFailureMessage("Solve3", status));
  }
  if (options.json) {
    google::protobuf::util::JsonPrintOptions json_options;
    json_options.always_print_primitive_fields = true;
    std::string json;
    const auto json_status = google::protobuf::util::MessageToJsonString(
        response, &json, json_options);
    if (!json_status.ok()) {
      return CommandResult::Failure("JSON output failed: " +
                                    std::string(json_status.message()));
    }
    out << json << "\n";
  } else {
    out << FormatSolve3Text(response);
  }
  out.flush();
  if (!out) return CommandResult::Failure("writing the answer failed");
  return CommandResult::Ok();
}

ParseResult<std::vector<Point3>> ReadTargets3(std::istream& in,
                                              BatchFormat format) {
  return format == BatchFormat::kCsv ? ReadCsv3(in) : ReadJsonl3(in);
}

std::string CsvResult3Header(bool stretch, bool soften) {
  std::string header =
      "x,y,z,outcome,elbow_x,elbow_y,elbow_z,end_x,end_y,end_z,elbow_angle,"
      "miss_distance";
  if (stretch) header += ",stretch_factor";
  if (soften) header += ",soften_distance";
  return header + "\n";
}

std::string FormatResult3Row(const Batch3ResultRow& row, BatchFormat format) {
  if (format == BatchFormat::kJsonl) {
    nlohmann::ordered_json object;
    object["x"] = row.target.x;
    object["y"] = row.target.y;
    object["z"] = row.target.z;
    object["outcome"] = OutcomeName(row.outcome);
    object["elbow_x"] = row.elbow.x;
    object["elbow_y"] = row.elbow.y;
    object["elbow_z"] = row.elbow.z;
    object["end_x"] = row.end.x;
    object["end_y"] = row.end.y;
    object["end_z"] = row.end.z;
    object["elbow_angle"] = row.elbow_angle;
    object["miss_distance"] = row.miss_distance;
    if (row.stretch_factor) object["stretch_factor"] = *row.stretch_factor;
    if (row.soften_distance) object["soften_distance"] = *row.soften_distance;
    return object.dump() + "\n";
  }
  std::string out = FormatNumber(row.target.x) + "," +
                    FormatNumber(row.target.y) + "," +
                    FormatNumber(row.target.z) + "," + OutcomeName(row.outcome);
  for (const double value :
       {row.elbow.x, row.elbow.y, row.elbow.z, row.end.x, row.end.y, row.end.z,
        row.elbow_angle, row.miss_distance}) {
    out += ',';
    out += FormatNumber(value);
  }
  for (const std::optional<double>& value :
       {row.stretch_factor, row.soften_distance}) {
    if (value) out += ',' + FormatNumber(*value);
  }
  out += '\n';
  return out;
}

CommandResult RunBatch3(const ConnectionOptions& connection,
                        const Batch3Options& options,
                        std::istream& stdin_stream,
                        std::ostream& stdout_stream) {
  BatchFiles files{options.in_path, options.out_path, options.chunk_size, ""};
  if (options.format == BatchFormat::kCsv) {
    files.header = CsvResult3Header(options.limb.stretch_max_ratio.has_value(),
                                    options.limb.soften != 0.0);
  }
  const auto stub = ik::v1::IkService::NewStub(MakeChannel(connection));
  return RunBatchFiles(
      files, stdin_stream, stdout_stream,
      [&options](std::istream& in) { return ReadTargets3(in, options.format); },
      [&](const std::vector<Point3>& targets, std::size_t begin,
          std::size_t end, std::ostream& out) {
        return SolveChunk3(*stub, connection, options, targets, begin, end,
                           out);
      });
}

}  // namespace ik::client
