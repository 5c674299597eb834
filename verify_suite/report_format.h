// Number and column formatting shared by ik-verify's text and SVG reports.
#ifndef IK_VERIFY_SUITE_REPORT_FORMAT_H_
#define IK_VERIFY_SUITE_REPORT_FORMAT_H_

#include <cstddef>
#include <cstdio>
#include <string>

namespace ik::verify {

// "1.23e-04": two decimals in scientific notation, for error columns.
inline std::string Sci(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2e", v);
  return buffer;
}

// `v` with `decimals` digits after the point.
inline std::string Fixed(double v, int decimals) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

// `s` padded with spaces to `width`: on the left when `right` (numbers), on
// the right otherwise (names). Longer strings are returned unchanged.
inline std::string Pad(std::string s, std::size_t width, bool right = true) {
  if (s.size() >= width) return s;
  const std::string fill(width - s.size(), ' ');
  return right ? fill + s : s + fill;
}

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_REPORT_FORMAT_H_
