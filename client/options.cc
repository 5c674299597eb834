#include "client/options.h"

#include <arpa/inet.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <system_error>

namespace ik::client {
std::string_view Trim(std::string_view text) {
  const std::size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string_view::npos) return {};
  const std::size_t end = text.find_last_not_of(" \t");
  return text.substr(begin, end - begin + 1);
}

std::string Quoted(std::string_view text, std::size_t max_chars) {
  if (text.size() > max_chars) {
    return "'" + std::string(text.substr(0, max_chars)) + "...'";
  }
  return "'" + std::string(text) + "'";
}

namespace {

// Parses the whole of `text` as a finite double; false otherwise.
bool ToFiniteDouble(std::string_view text, double* value) {
  text = Trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

}  // namespace

absl::StatusOr<double> ParseFiniteNumber(std::string_view flag,
                                         std::string_view text) {
  double value = 0.0;
  if (!ToFiniteDouble(text, &value)) {
    return absl::InvalidArgumentError(
        std::string(flag) + ": expected a finite number, got " + Quoted(text));
  }
  return value;
}

absl::StatusOr<BoneLengths> ParseBoneLengths(std::string_view upper,
                                             std::string_view lower) {
  const absl::StatusOr<double> upper_length =
      ParseFiniteNumber("--upper", upper);
  if (!upper_length.ok()) return upper_length.status();
  const absl::StatusOr<double> lower_length =
      ParseFiniteNumber("--lower", lower);
  if (!lower_length.ok()) return lower_length.status();
  return BoneLengths{*upper_length, *lower_length};
}

absl::StatusOr<Point2> ParsePoint(std::string_view flag,
                                  std::string_view text) {
  const std::size_t comma = text.find(',');
  Point2 point;
  if (comma == std::string_view::npos ||
      !ToFiniteDouble(text.substr(0, comma), &point.x) ||
      !ToFiniteDouble(text.substr(comma + 1), &point.y)) {
    return absl::InvalidArgumentError(
        std::string(flag) + ": expected x,y (two finite numbers), got " +
        Quoted(text));
  }
  return point;
}

std::vector<std::string_view> SplitAtCommas(std::string_view text) {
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

absl::StatusOr<Vec3> ParseVec3(std::string_view flag, std::string_view text) {
  const std::vector<std::string_view> fields = SplitAtCommas(text);
  Vec3 point;
  bool ok = fields.size() == 3;
  double* values[] = {&point.x, &point.y, &point.z};
  for (std::size_t i = 0; ok && i < 3; ++i) {
    ok = ToFiniteDouble(fields[i], values[i]);
  }
  if (!ok) {
    return absl::InvalidArgumentError(
        std::string(flag) + ": expected x,y,z (three finite numbers), got " +
        Quoted(text));
  }
  return point;
}

absl::StatusOr<ik::v1::Bend> ParseBend(std::string_view flag,
                                       std::string_view text) {
  const std::string_view word = Trim(text);
  if (word == "positive") return ik::v1::BEND_POSITIVE;
  if (word == "negative") return ik::v1::BEND_NEGATIVE;
  return absl::InvalidArgumentError(std::string(flag) +
                                    ": expected positive or negative, got " +
                                    Quoted(text));
}

std::string AnswerFieldName(ik::v1::BatchAnswerField field) {
  constexpr std::string_view kPrefix = "BATCH_ANSWER_FIELD_";
  std::string name =
      ik::v1::BatchAnswerField_Name(field).substr(kPrefix.size());
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return name;
}

absl::StatusOr<std::vector<ik::v1::BatchAnswerField>> ParseAnswerFields(
    std::string_view flag, std::string_view text, bool spatial) {
  std::vector<ik::v1::BatchAnswerField> known;
  std::string accepted;
  for (int value = ik::v1::BatchAnswerField_MIN + 1;
       value <= ik::v1::BatchAnswerField_MAX; ++value) {
    const auto field = static_cast<ik::v1::BatchAnswerField>(value);
    if (!ik::v1::BatchAnswerField_IsValid(value) ||
        (!spatial && field == ik::v1::BATCH_ANSWER_FIELD_ELBOW)) {
      continue;
    }
    known.push_back(field);
    accepted += (accepted.empty() ? "" : ", ") + AnswerFieldName(field);
  }
  std::vector<ik::v1::BatchAnswerField> fields;
  for (const std::string_view word : SplitAtCommas(text)) {
    const std::string_view name = Trim(word);
    const auto match = std::find_if(
        known.begin(), known.end(),
        [name](auto field) { return AnswerFieldName(field) == name; });
    if (match == known.end()) {
      return absl::InvalidArgumentError(
          std::string(flag) + ": expected a comma-separated list of " +
          accepted + ", got " + Quoted(word) +
          (name == "elbow" ? " (elbow only in ik batch3)" : ""));
    }
    fields.push_back(*match);
  }
  return fields;
}

absl::StatusOr<std::int64_t> ParseInteger(std::string_view flag,
                                          std::string_view text,
                                          std::int64_t min, std::int64_t max) {
  const std::string_view digits = Trim(text);
  std::int64_t value = 0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (digits.empty() || ec != std::errc() || ptr != end || value < min ||
      value > max) {
    return absl::InvalidArgumentError(
        std::string(flag) + ": expected an integer in [" + std::to_string(min) +
        ", " + std::to_string(max) + "], got " + Quoted(text));
  }
  return value;
}

absl::StatusOr<std::chrono::milliseconds> ParseDuration(
    std::string_view flag, std::string_view text,
    std::chrono::milliseconds max) {
  std::string_view body = Trim(text);
  double scale_ms = 0.0;
  if (body.ends_with("ms")) {
    scale_ms = 1.0;
    body.remove_suffix(2);
  } else if (body.ends_with("s")) {
    scale_ms = 1000.0;
    body.remove_suffix(1);
  } else if (body.ends_with("m")) {
    scale_ms = 60000.0;
    body.remove_suffix(1);
  }
  double amount = 0.0;
  const bool parsed = scale_ms > 0.0 && !body.empty() && body.front() != '-' &&
                      body.front() != '+' && ToFiniteDouble(body, &amount);
  const double ms = std::round(amount * scale_ms);
  if (!parsed || ms < 1.0 || ms > static_cast<double>(max.count())) {
    return absl::InvalidArgumentError(
        std::string(flag) +
        ": expected a duration like 500ms, 10s or 1m (at most " +
        std::to_string(max.count() / 1000) + "s), got " + Quoted(text));
  }
  return std::chrono::milliseconds(static_cast<std::int64_t>(ms));
}

absl::StatusOr<std::string> ParseServerTarget(std::string_view server) {
  const std::string_view text = Trim(server);
  if (text.empty()) {
    return absl::InvalidArgumentError("--server: expected host:port, got " +
                                      Quoted(server));
  }
  for (std::string_view scheme :
       {"dns:", "ipv4:", "ipv6:", "unix:", "unix-abstract:"}) {
    if (text.starts_with(scheme)) return std::string(text);
  }
  if (text.find(',') == std::string_view::npos) return std::string(text);
  // A list: each entry IP:PORT, all of one family.
  std::string addresses;
  std::string_view family;
  std::string_view rest = text;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view entry = Trim(rest.substr(0, comma));
    const std::size_t colon = entry.rfind(':');
    std::string_view host =
        colon == std::string_view::npos ? "" : entry.substr(0, colon);
    const std::string_view port =
        colon == std::string_view::npos ? "" : entry.substr(colon + 1);
    std::string_view entry_family = "ipv4";
    if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
      host = host.substr(1, host.size() - 2);
      entry_family = "ipv6";
    }
    unsigned char ip[16];
    int port_number = 0;
    const auto [end, ec] =
        std::from_chars(port.data(), port.data() + port.size(), port_number);
    const bool ok = !host.empty() &&
                    inet_pton(entry_family == "ipv4" ? AF_INET : AF_INET6,
                              std::string(host).c_str(), ip) == 1 &&
                    !port.empty() && ec == std::errc() &&
                    end == port.data() + port.size() && port_number >= 1 &&
                    port_number <= 65535 &&
                    (family.empty() || family == entry_family);
    if (!ok) {
      return absl::InvalidArgumentError(
          "--server: a list of servers takes IP:PORT entries of one family "
          "(127.0.0.1:50051,127.0.0.1:50052 or [::1]:50051,[::1]:50052; for "
          "a DNS name use dns:///NAME:PORT), got " +
          Quoted(entry) + " in " + Quoted(text));
    }
    family = entry_family;
    if (!addresses.empty()) addresses += ',';
    addresses += entry;
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  return std::string(family) + ":" + addresses;
}

absl::StatusOr<LoadBalancing> ParseLoadBalancing(std::string_view flag,
                                                 std::string_view text) {
  const std::string_view word = Trim(text);
  if (word == "pick_first") return LoadBalancing::kPickFirst;
  if (word == "round_robin") return LoadBalancing::kRoundRobin;
  return absl::InvalidArgumentError(
      std::string(flag) + ": expected pick_first or round_robin, got " +
      Quoted(text));
}

absl::StatusOr<ConnectionOptions> ParseConnectionOptions(
    std::string_view server, std::string_view timeout_seconds) {
  ConnectionOptions options;
  const absl::StatusOr<std::string> target = ParseServerTarget(server);
  if (!target.ok()) return target.status();
  options.server = target.value();
  if (!ToFiniteDouble(timeout_seconds, &options.timeout_seconds) ||
      options.timeout_seconds <= 0.0 ||
      options.timeout_seconds > kMaxTimeoutSeconds) {
    return absl::InvalidArgumentError(
        "--timeout-seconds: expected seconds in (0, 86400], got " +
        Quoted(timeout_seconds));
  }
  return options;
}

absl::StatusOr<LimbOptions> ParseLimbOptions(const LimbFlags& flags) {
  LimbOptions options;
  const absl::StatusOr<BoneLengths> lengths =
      ParseBoneLengths(flags.upper, flags.lower);
  if (!lengths.ok()) return lengths.status();
  const absl::StatusOr<Point2> root = ParsePoint("--root", flags.root);
  if (!root.ok()) return root.status();
  const absl::StatusOr<ik::v1::Bend> bend = ParseBend("--bend", flags.bend);
  if (!bend.ok()) return bend.status();
  const absl::StatusOr<double> tolerance =
      ParseFiniteNumber("--tolerance", flags.tolerance);
  if (!tolerance.ok()) return tolerance.status();
  options.upper_length = lengths->upper;
  options.lower_length = lengths->lower;
  options.root = *root;
  options.bend = *bend;
  options.tolerance = *tolerance;
  return options;
}

void FillLimb(const LimbOptions& options, ik::v1::Limb2* limb) {
  limb->set_upper_length(options.upper_length);
  limb->set_lower_length(options.lower_length);
  limb->mutable_root()->set_x(options.root.x);
  limb->mutable_root()->set_y(options.root.y);
}

void SetVec3(const Vec3& point, ik::v1::Vec3* vec) {
  vec->set_x(point.x);
  vec->set_y(point.y);
  vec->set_z(point.z);
}

namespace {

template <typename Request>
void FillSolve3Fields(const Limb3Options& options, Request* request) {
  ik::v1::Limb3* limb = request->mutable_limb();
  SetVec3(options.root, limb->mutable_root());
  limb->set_upper_length(options.upper_length);
  limb->set_lower_length(options.lower_length);
  SetVec3(options.pole, request->mutable_pole());
  request->set_tolerance(options.tolerance);
  if (options.stretch_max_ratio) {
    request->mutable_stretch()->set_enabled(true);
    request->mutable_stretch()->set_max_ratio(*options.stretch_max_ratio);
  }
  request->set_soften(options.soften);
  if (options.elbow_limits_rad) {
    request->mutable_elbow_limits()->set_min_angle(
        options.elbow_limits_rad->first);
    request->mutable_elbow_limits()->set_max_angle(
        options.elbow_limits_rad->second);
  }
}

}  // namespace

void FillSolve3Request(const Limb3Options& options,
                       ik::v1::Solve3Request* request) {
  FillSolve3Fields(options, request);
}

void FillSolve3Request(const Limb3Options& options,
                       ik::v1::Solve3BatchRequest* request) {
  FillSolve3Fields(options, request);
}

}  // namespace ik::client
