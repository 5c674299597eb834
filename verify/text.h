// Small string helpers for messages and files.
//
// Debian's Abseil is built with its own string_view (not std::string_view),
// so absl::StrCat and friends do not take the std types this code uses; these
// few helpers replace them.
#ifndef IK_VERIFY_TEXT_H_
#define IK_VERIFY_TEXT_H_

#include <charconv>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "absl/strings/string_view.h"

namespace ik::verify::text {

// Shortest decimal that reads back as exactly `v` ("0.1", "-0", "1e+300",
// "nan", "inf").
inline std::string Num(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

namespace internal {
inline void Append(std::string& out, std::string_view s) { out += s; }
inline void Append(std::string& out, const char* s) { out += s; }
inline void Append(std::string& out, const std::string& s) { out += s; }
inline void Append(std::string& out, char c) { out += c; }
// For absl::Status::message().
inline void Append(std::string& out, absl::string_view s) {
  out.append(s.data(), s.size());
}
template <typename T>
requires std::is_arithmetic_v<T>
void Append(std::string& out, T v) {
  if constexpr (std::is_floating_point_v<T>) {
    out += Num(static_cast<double>(v));
  } else {
    out += std::to_string(v);
  }
}
}  // namespace internal

// Concatenates strings, characters and numbers (doubles as Num).
template <typename... Args>
std::string Cat(const Args&... args) {
  std::string out;
  (internal::Append(out, args), ...);
  return out;
}

inline std::string Join(const std::vector<std::string>& parts,
                        std::string_view separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += separator;
    out += parts[i];
  }
  return out;
}

inline std::vector<std::string_view> Split(std::string_view text, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(sep, start);
    if (end == std::string_view::npos) {
      out.push_back(text.substr(start));
      return out;
    }
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
}

inline std::string_view Strip(std::string_view text) {
  const std::size_t begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string_view::npos) return {};
  const std::size_t end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

}  // namespace ik::verify::text

#endif  // IK_VERIFY_TEXT_H_
