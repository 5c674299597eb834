// Names of the domain enums.
#include "ik/types.h"

namespace ik {

std::string_view OutcomeName(Outcome outcome) {
  switch (outcome) {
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

}  // namespace ik
