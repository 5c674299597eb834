#include "client/batch_io.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "client/format.h"

namespace ik::client {
namespace {

// At most this much of a bad line or value is quoted in an error.
constexpr std::size_t kMaxQuoted = 80;

// A bad line or value, quoted for an error (at most kMaxQuoted characters).
std::string QuotedShort(std::string_view text) {
  return Quoted(text, kMaxQuoted);
}

std::string LineError(std::size_t line, const std::string& what) {
  return "line " + std::to_string(line) + ": " + what;
}

// Reads one line without its "\n" or trailing "\r"; false at end of input.
bool NextLine(std::istream& in, std::string* line) {
  if (!std::getline(in, *line)) return false;
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return true;
}

// Parses one CSV field as a finite number; empty error when fine.
std::string CsvNumber(std::string_view field, const char* name, double* value) {
  const ParseResult<double> parsed = ParseFiniteNumber(name, field);
  if (parsed.ok()) {
    *value = parsed.value;
    return "";
  }
  return std::string("bad ") + name + " value " + QuotedShort(field) +
         " (expected a finite number)";
}

ParseResult<std::vector<Point2>> ReadCsv(std::istream& in) {
  using Result = ParseResult<std::vector<Point2>>;
  std::vector<Point2> targets;
  std::string line;
  std::size_t number = 0;
  bool have_header = false;
  while (NextLine(in, &line)) {
    ++number;
    std::string_view text = line;
    if (number == 1 && text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    if (Trim(text).empty()) continue;
    const std::size_t comma = text.find(',');
    const std::size_t second = comma == std::string_view::npos
                                   ? std::string_view::npos
                                   : text.find(',', comma + 1);
    if (!have_header) {
      if (comma == std::string_view::npos || second != std::string_view::npos ||
          Trim(text.substr(0, comma)) != "x" ||
          Trim(text.substr(comma + 1)) != "y") {
        return Result::Error(LineError(
            number, "expected the header row x,y, got " + QuotedShort(text)));
      }
      have_header = true;
      continue;
    }
    if (comma == std::string_view::npos || second != std::string_view::npos) {
      return Result::Error(LineError(
          number, "expected two values x,y, got " + QuotedShort(text)));
    }
    Point2 target;
    std::string error = CsvNumber(text.substr(0, comma), "x", &target.x);
    if (error.empty())
      error = CsvNumber(text.substr(comma + 1), "y", &target.y);
    if (!error.empty()) return Result::Error(LineError(number, error));
    targets.push_back(target);
  }
  if (in.bad()) return Result::Error("reading failed");
  if (!have_header) {
    return Result::Error(
        LineError(number + 1, "expected the header row x,y, got end of input"));
  }
  return {std::move(targets)};
}

std::string JsonNumber(const nlohmann::json& object, const char* name,
                       double* value) {
  const auto it = object.find(name);
  if (it == object.end()) return std::string("missing \"") + name + "\"";
  if (!it->is_number() || !std::isfinite(it->get<double>())) {
    return std::string("bad ") + name + " value " + QuotedShort(it->dump()) +
           " (expected a finite number)";
  }
  *value = it->get<double>();
  return "";
}

ParseResult<std::vector<Point2>> ReadJsonl(std::istream& in) {
  using Result = ParseResult<std::vector<Point2>>;
  std::vector<Point2> targets;
  std::string line;
  std::size_t number = 0;
  while (NextLine(in, &line)) {
    ++number;
    if (Trim(line).empty()) continue;
    const nlohmann::json object =
        nlohmann::json::parse(line, /*cb=*/nullptr, /*allow_exceptions=*/false);
    if (!object.is_object()) {
      return Result::Error(
          LineError(number, "expected a JSON object {\"x\":..,\"y\":..}, got " +
                                QuotedShort(Trim(line))));
    }
    Point2 target;
    std::string error = JsonNumber(object, "x", &target.x);
    if (error.empty()) error = JsonNumber(object, "y", &target.y);
    if (!error.empty()) {
      return Result::Error(
          LineError(number, error + " in " + QuotedShort(line)));
    }
    targets.push_back(target);
  }
  if (in.bad()) return Result::Error("reading failed");
  return {std::move(targets)};
}

}  // namespace

ParseResult<BatchFormat> ParseBatchFormat(std::string_view flag,
                                          std::string_view text) {
  const std::string_view word = Trim(text);
  if (word == "csv") return {BatchFormat::kCsv};
  if (word == "jsonl") return {BatchFormat::kJsonl};
  return ParseResult<BatchFormat>::Error(
      std::string(flag) + ": expected csv or jsonl, got " + QuotedShort(text));
}

ParseResult<std::vector<Point2>> ReadTargets(std::istream& in,
                                             BatchFormat format) {
  return format == BatchFormat::kCsv ? ReadCsv(in) : ReadJsonl(in);
}

std::string CsvResultHeader(bool stretch_factor, bool soften_distance) {
  std::string header =
      "x,y,outcome,shoulder_angle,elbow_angle,miss_distance,end_x,end_y";
  if (stretch_factor) header += ",stretch_factor";
  if (soften_distance) header += ",soften_distance";
  return header + "\n";
}

std::string FormatResultRow(const BatchResultRow& row, BatchFormat format) {
  if (format == BatchFormat::kJsonl) {
    nlohmann::ordered_json object;
    object["x"] = row.target.x;
    object["y"] = row.target.y;
    object["outcome"] = OutcomeName(row.outcome);
    object["shoulder_angle"] = row.shoulder_angle;
    object["elbow_angle"] = row.elbow_angle;
    object["miss_distance"] = row.miss_distance;
    object["end_x"] = row.end_x;
    object["end_y"] = row.end_y;
    if (row.stretch_factor) object["stretch_factor"] = *row.stretch_factor;
    if (row.soften_distance) object["soften_distance"] = *row.soften_distance;
    return object.dump() + "\n";
  }
  std::string out;
  out.reserve(160);
  out += FormatNumber(row.target.x);
  out += ',';
  out += FormatNumber(row.target.y);
  out += ',';
  out += OutcomeName(row.outcome);
  for (const double value : {row.shoulder_angle, row.elbow_angle,
                             row.miss_distance, row.end_x, row.end_y}) {
    out += ',';
    out += FormatNumber(value);
  }
  for (const std::optional<double>& value :
       {row.stretch_factor, row.soften_distance}) {
    if (!value) continue;
    out += ',';
    out += FormatNumber(*value);
  }
  out += '\n';
  return out;
}

}  // namespace ik::client
