// Names of the verifier's enums.
#include "verify/types.h"

#include <algorithm>
#include <cctype>
#include <string>

namespace ik::verify {
namespace {

std::string Lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return out;
}

}  // namespace

std::string_view OutcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kUnspecified:
      return "unspecified";
    case Outcome::kReached:
      return "reached";
    case Outcome::kReachedSingular:
      return "reached_singular";
    case Outcome::kTooFar:
      return "too_far";
    case Outcome::kTooClose:
      return "too_close";
    case Outcome::kTargetAtRoot:
      return "target_at_root";
    case Outcome::kLimited:
      return "limited";
  }
  return "unknown";
}

std::string_view BendName(Bend bend) {
  return bend == Bend::kNegative ? "negative" : "positive";
}

std::optional<Outcome> ParseOutcome(std::string_view name) {
  const std::string n = Lower(name);
  for (Outcome o :
       {Outcome::kUnspecified, Outcome::kReached, Outcome::kReachedSingular,
        Outcome::kTooFar, Outcome::kTooClose, Outcome::kTargetAtRoot,
        Outcome::kLimited}) {
    if (n == OutcomeName(o)) return o;
  }
  return std::nullopt;
}

std::optional<Bend> ParseBend(std::string_view name) {
  const std::string n = Lower(name);
  // The proto's spellings are accepted too, and "unspecified" means positive
  // as it does in the API.
  if (n == "positive" || n == "bend_positive" || n == "+" || n == "+1" ||
      n == "1" || n == "unspecified" || n == "bend_unspecified" || n.empty()) {
    return Bend::kPositive;
  }
  if (n == "negative" || n == "bend_negative" || n == "-" || n == "-1") {
    return Bend::kNegative;
  }
  return std::nullopt;
}

}  // namespace ik::verify
