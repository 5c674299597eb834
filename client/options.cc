#include "client/options.h"

#include <arpa/inet.h>
#include <sys/socket.h>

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

ParseResult<double> ParseFiniteNumber(std::string_view flag,
                                      std::string_view text) {
  double value = 0.0;
  if (!ToFiniteDouble(text, &value)) {
    return ParseResult<double>::Error(
        std::string(flag) + ": expected a finite number, got " + Quoted(text));
  }
  return {value};
}

ParseResult<Point2> ParsePoint(std::string_view flag, std::string_view text) {
  const std::size_t comma = text.find(',');
  Point2 point;
  if (comma == std::string_view::npos ||
      !ToFiniteDouble(text.substr(0, comma), &point.x) ||
      !ToFiniteDouble(text.substr(comma + 1), &point.y)) {
    return ParseResult<Point2>::Error(
        std::string(flag) + ": expected x,y (two finite numbers), got " +
        Quoted(text));
  }
  return {point};
}

ParseResult<ik::v1::Bend> ParseBend(std::string_view flag,
                                    std::string_view text) {
  const std::string_view word = Trim(text);
  if (word == "positive") return {ik::v1::BEND_POSITIVE};
  if (word == "negative") return {ik::v1::BEND_NEGATIVE};
  return ParseResult<ik::v1::Bend>::Error(
      std::string(flag) + ": expected positive or negative, got " +
      Quoted(text));
}

ParseResult<std::int64_t> ParseInteger(std::string_view flag,
                                       std::string_view text, std::int64_t min,
                                       std::int64_t max) {
  const std::string_view digits = Trim(text);
  std::int64_t value = 0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (digits.empty() || ec != std::errc() || ptr != end || value < min ||
      value > max) {
    return ParseResult<std::int64_t>::Error(
        std::string(flag) + ": expected an integer in [" + std::to_string(min) +
        ", " + std::to_string(max) + "], got " + Quoted(text));
  }
  return {value};
}

ParseResult<std::chrono::milliseconds> ParseDuration(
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
    return ParseResult<std::chrono::milliseconds>::Error(
        std::string(flag) +
        ": expected a duration like 500ms, 10s or 1m (at most " +
        std::to_string(max.count() / 1000) + "s), got " + Quoted(text));
  }
  return {std::chrono::milliseconds(static_cast<std::int64_t>(ms))};
}

ParseResult<std::string> ParseServerTarget(std::string_view server) {
  using Result = ParseResult<std::string>;
  const std::string_view text = Trim(server);
  if (text.empty()) {
    return Result::Error("--server: expected host:port, got " + Quoted(server));
  }
  for (std::string_view scheme :
       {"dns:", "ipv4:", "ipv6:", "unix:", "unix-abstract:"}) {
    if (text.starts_with(scheme)) return {std::string(text)};
  }
  if (text.find(',') == std::string_view::npos) return {std::string(text)};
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
      return Result::Error(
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
  return {std::string(family) + ":" + addresses};
}

ParseResult<LoadBalancing> ParseLoadBalancing(std::string_view flag,
                                              std::string_view text) {
  const std::string_view word = Trim(text);
  if (word == "pick_first") return {LoadBalancing::kPickFirst};
  if (word == "round_robin") return {LoadBalancing::kRoundRobin};
  return ParseResult<LoadBalancing>::Error(
      std::string(flag) + ": expected pick_first or round_robin, got " +
      Quoted(text));
}

ParseResult<ConnectionOptions> ParseConnectionOptions(
    std::string_view server, std::string_view timeout_seconds) {
  ConnectionOptions options;
  const ParseResult<std::string> target = ParseServerTarget(server);
  if (!target.ok()) return ParseResult<ConnectionOptions>::Error(target.error);
  options.server = target.value;
  if (!ToFiniteDouble(timeout_seconds, &options.timeout_seconds) ||
      options.timeout_seconds <= 0.0 ||
      options.timeout_seconds > kMaxTimeoutSeconds) {
    return ParseResult<ConnectionOptions>::Error(
        "--timeout: expected seconds in (0, 86400], got " +
        Quoted(timeout_seconds));
  }
  return {options};
}

ParseResult<LimbOptions> ParseLimbOptions(const LimbFlags& flags) {
  LimbOptions options;
  const ParseResult<double> upper = ParseFiniteNumber("--upper", flags.upper);
  if (!upper.ok()) return ParseResult<LimbOptions>::Error(upper.error);
  const ParseResult<double> lower = ParseFiniteNumber("--lower", flags.lower);
  if (!lower.ok()) return ParseResult<LimbOptions>::Error(lower.error);
  const ParseResult<Point2> root = ParsePoint("--root", flags.root);
  if (!root.ok()) return ParseResult<LimbOptions>::Error(root.error);
  const ParseResult<ik::v1::Bend> bend = ParseBend("--bend", flags.bend);
  if (!bend.ok()) return ParseResult<LimbOptions>::Error(bend.error);
  const ParseResult<double> tolerance =
      ParseFiniteNumber("--tolerance", flags.tolerance);
  if (!tolerance.ok()) return ParseResult<LimbOptions>::Error(tolerance.error);
  options.upper_length = upper.value;
  options.lower_length = lower.value;
  options.root = root.value;
  options.bend = bend.value;
  options.tolerance = tolerance.value;
  return {options};
}

void FillLimb(const LimbOptions& options, ik::v1::Limb2* limb) {
  limb->set_upper_length(options.upper_length);
  limb->set_lower_length(options.lower_length);
  limb->mutable_root()->set_x(options.root.x);
  limb->mutable_root()->set_y(options.root.y);
}

}  // namespace ik::client
