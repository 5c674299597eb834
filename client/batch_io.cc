// The batch file formats; see batch_io.h.
#include "client/batch_io.h"

#include <array>
#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "client/format.h"

namespace ik::client {
namespace {

// At most this much of a bad line or value is quoted in an error.
constexpr std::size_t kMaxQuoted = 80;

// A bad line or value, quoted for an error (at most kMaxQuoted characters).
std::string QuotedShort(std::string_view text) {
  return Quoted(text, kMaxQuoted);
}

absl::Status LineError(std::size_t line, const std::string& what) {
  return absl::InvalidArgumentError("line " + std::to_string(line) + ": " +
                                    what);
}

// Reads one line without its "\n" or trailing "\r"; false at end of input.
bool NextLine(std::istream& in, std::string* line) {
  if (!std::getline(in, *line)) return false;
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return true;
}

// The coordinate names of a target of N numbers: x,y or x,y,z.
template <std::size_t N>
using Names = std::array<const char*, N>;

template <std::size_t N>
std::string Joined(const Names<N>& names, const char* before,
                   const char* after) {
  std::string text;
  for (const char* name : names) {
    if (!text.empty()) text += ',';
    text += std::string(before) + name + after;
  }
  return text;
}

// "bad x value '<field>' (expected a finite number)".
std::string BadValue(const char* name, std::string_view field) {
  return std::string("bad ") + name + " value " + QuotedShort(field) +
         " (expected a finite number)";
}

// CSV: a header row of `names`, then rows of N finite numbers.
template <std::size_t N>
absl::StatusOr<std::vector<std::array<double, N>>> ReadCsvRows(
    std::istream& in, const Names<N>& names) {
  static_assert(N == 2 || N == 3);
  const std::string header = Joined(names, "", "");
  const char* count = N == 2 ? "two" : "three";
  std::vector<std::array<double, N>> rows;
  std::string line;
  std::size_t number = 0;
  bool have_header = false;
  while (NextLine(in, &line)) {
    ++number;
    std::string_view text = line;
    if (number == 1 && text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    if (Trim(text).empty()) continue;
    const std::vector<std::string_view> fields = SplitAtCommas(text);
    if (!have_header) {
      bool is_header = fields.size() == N;
      for (std::size_t i = 0; is_header && i < N; ++i) {
        is_header = Trim(fields[i]) == names[i];
      }
      if (!is_header) {
        return LineError(number, "expected the header row " + header +
                                     ", got " + QuotedShort(text));
      }
      have_header = true;
      continue;
    }
    if (fields.size() != N) {
      return LineError(number, std::string("expected ") + count + " values " +
                                   header + ", got " + QuotedShort(text));
    }
    std::array<double, N> row;
    for (std::size_t i = 0; i < N; ++i) {
      const absl::StatusOr<double> value =
          ParseFiniteNumber(names[i], fields[i]);
      if (!value.ok()) return LineError(number, BadValue(names[i], fields[i]));
      row[i] = *value;
    }
    rows.push_back(row);
  }
  if (in.bad()) return absl::DataLossError("reading failed");
  if (!have_header) {
    return LineError(
        number + 1, "expected the header row " + header + ", got end of input");
  }
  return rows;
}

// JSON Lines: one object per line with a finite number under each name.
template <std::size_t N>
absl::StatusOr<std::vector<std::array<double, N>>> ReadJsonlRows(
    std::istream& in, const Names<N>& names) {
  const std::string shape = "{" + Joined(names, "\"", "\":..") + "}";
  std::vector<std::array<double, N>> rows;
  std::string line;
  std::size_t number = 0;
  while (NextLine(in, &line)) {
    ++number;
    if (Trim(line).empty()) continue;
    const nlohmann::json object =
        nlohmann::json::parse(line, /*cb=*/nullptr, /*allow_exceptions=*/false);
    if (!object.is_object()) {
      return LineError(number, "expected a JSON object " + shape + ", got " +
                                   QuotedShort(Trim(line)));
    }
    std::array<double, N> row;
    for (std::size_t i = 0; i < N; ++i) {
      const auto it = object.find(names[i]);
      std::string error;
      if (it == object.end()) {
        error = std::string("missing \"") + names[i] + "\"";
      } else if (!it->is_number() ||
                 !std::isfinite(it->template get<double>())) {
        error = BadValue(names[i], it->dump());
      }
      if (!error.empty()) {
        return LineError(number, error + " in " + QuotedShort(line));
      }
      row[i] = it->template get<double>();
    }
    rows.push_back(row);
  }
  if (in.bad()) return absl::DataLossError("reading failed");
  return rows;
}

template <std::size_t N>
absl::StatusOr<std::vector<std::array<double, N>>> ReadRows(
    std::istream& in, BatchFormat format, const Names<N>& names) {
  return format == BatchFormat::kCsv ? ReadCsvRows(in, names)
                                     : ReadJsonlRows(in, names);
}

}  // namespace

absl::StatusOr<BatchFormat> ParseBatchFormat(std::string_view flag,
                                             std::string_view text) {
  const std::string_view word = Trim(text);
  if (word == "csv") return BatchFormat::kCsv;
  if (word == "jsonl") return BatchFormat::kJsonl;
  return absl::InvalidArgumentError(
      std::string(flag) + ": expected csv or jsonl, got " + QuotedShort(text));
}

absl::StatusOr<std::vector<Point2>> ReadTargets(std::istream& in,
                                                BatchFormat format) {
  auto rows = ReadRows<2>(in, format, {"x", "y"});
  if (!rows.ok()) return rows.status();
  std::vector<Point2> targets;
  targets.reserve(rows->size());
  for (const auto& [x, y] : *rows) targets.push_back({x, y});
  return targets;
}

absl::StatusOr<std::vector<Vec3>> ReadTargets3(std::istream& in,
                                               BatchFormat format) {
  auto rows = ReadRows<3>(in, format, {"x", "y", "z"});
  if (!rows.ok()) return rows.status();
  std::vector<Vec3> targets;
  targets.reserve(rows->size());
  for (const auto& [x, y, z] : *rows) targets.push_back({x, y, z});
  return targets;
}

std::string CsvResultHeader(const BatchAnswerSelection& columns) {
  std::string header = "x,y,outcome";
  if (columns.angles) header += ",shoulder_angle,elbow_angle";
  if (columns.miss_distance) header += ",miss_distance";
  if (columns.end) header += ",end_x,end_y";
  if (columns.stretch_factor) header += ",stretch_factor";
  if (columns.soften_distance) header += ",soften_distance";
  return header + "\n";
}

namespace {

// The optional columns of a row, by name, in header order, written to
// `object` (JSON Lines) or appended to `out` (CSV).
void AppendColumns(
    std::initializer_list<std::pair<const char*, std::optional<double>>>
        columns,
    BatchFormat format, nlohmann::ordered_json& object, std::string& out) {
  for (const auto& [name, value] : columns) {
    if (!value) continue;
    if (format == BatchFormat::kJsonl) {
      object[name] = *value;
    } else {
      out += ',';
      out += FormatNumber(*value);
    }
  }
}

// Finishes a row: the JSON object or the CSV text, '\n'-terminated.
std::string FinishRow(BatchFormat format, const nlohmann::ordered_json& object,
                      std::string& out) {
  if (format == BatchFormat::kJsonl) return object.dump() + "\n";
  out += '\n';
  return std::move(out);
}

std::optional<double> Coordinate(const std::optional<Vec3>& point,
                                 double Vec3::*coordinate) {
  if (!point) return std::nullopt;
  return (*point).*coordinate;
}

}  // namespace

std::string FormatResultRow(const BatchResultRow& row, BatchFormat format) {
  nlohmann::ordered_json object;
  std::string out;
  if (format == BatchFormat::kJsonl) {
    object["x"] = row.target.x;
    object["y"] = row.target.y;
    object["outcome"] = OutcomeName(row.outcome);
  } else {
    out.reserve(160);
    out += FormatNumber(row.target.x);
    out += ',';
    out += FormatNumber(row.target.y);
    out += ',';
    out += OutcomeName(row.outcome);
  }
  AppendColumns({{"shoulder_angle", row.shoulder_angle},
                 {"elbow_angle", row.elbow_angle},
                 {"miss_distance", row.miss_distance},
                 {"end_x", row.end_x},
                 {"end_y", row.end_y},
                 {"stretch_factor", row.stretch_factor},
                 {"soften_distance", row.soften_distance}},
                format, object, out);
  return FinishRow(format, object, out);
}

std::string CsvResult3Header(const BatchAnswerSelection& columns) {
  std::string header = "x,y,z,outcome";
  if (columns.elbow) header += ",elbow_x,elbow_y,elbow_z";
  if (columns.end) header += ",end_x,end_y,end_z";
  if (columns.angles) header += ",elbow_angle";
  if (columns.miss_distance) header += ",miss_distance";
  if (columns.stretch_factor) header += ",stretch_factor";
  if (columns.soften_distance) header += ",soften_distance";
  return header + "\n";
}

std::string FormatResult3Row(const Batch3ResultRow& row, BatchFormat format) {
  nlohmann::ordered_json object;
  std::string out;
  if (format == BatchFormat::kJsonl) {
    object["x"] = row.target.x;
    object["y"] = row.target.y;
    object["z"] = row.target.z;
    object["outcome"] = OutcomeName(row.outcome);
  } else {
    out = FormatNumber(row.target.x) + "," + FormatNumber(row.target.y) + "," +
          FormatNumber(row.target.z) + "," + OutcomeName(row.outcome);
  }
  AppendColumns({{"elbow_x", Coordinate(row.elbow, &Vec3::x)},
                 {"elbow_y", Coordinate(row.elbow, &Vec3::y)},
                 {"elbow_z", Coordinate(row.elbow, &Vec3::z)},
                 {"end_x", Coordinate(row.end, &Vec3::x)},
                 {"end_y", Coordinate(row.end, &Vec3::y)},
                 {"end_z", Coordinate(row.end, &Vec3::z)},
                 {"elbow_angle", row.elbow_angle},
                 {"miss_distance", row.miss_distance},
                 {"stretch_factor", row.stretch_factor},
                 {"soften_distance", row.soften_distance}},
                format, object, out);
  return FinishRow(format, object, out);
}

}  // namespace ik::client
