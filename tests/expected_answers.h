// Test support: the service's planar answers compared with the solver's answer
// to inputs the test builds itself, without the service's converters
// (server/service/proto_convert.h), so that a conversion bug cannot cancel out.
#ifndef IK_TESTS_EXPECTED_ANSWERS_H_
#define IK_TESTS_EXPECTED_ANSWERS_H_

#include <sstream>
#include <string>

#include "gtest/gtest.h"
#include "ik/two_bone_solver.h"
#include "ik/types.h"
#include "ik/v1/ik.pb.h"

namespace ik::testing {

// The ik.v1 value ik.proto documents for `outcome`, written out case by case
// (the service casts).
constexpr v1::Outcome ProtoOutcome(Outcome outcome) {
  switch (outcome) {
    case Outcome::kReached:
      return v1::REACHED;
    case Outcome::kReachedSingular:
      return v1::REACHED_SINGULAR;
    case Outcome::kTooFar:
      return v1::TOO_FAR;
    case Outcome::kTooClose:
      return v1::TOO_CLOSE;
    case Outcome::kTargetAtRoot:
      return v1::TARGET_AT_ROOT;
    case Outcome::kLimited:
      return v1::LIMITED;
  }
  return v1::OUTCOME_UNSPECIFIED;
}

namespace internal {

inline void CompareValue(const std::string& field, double got, double want,
                         std::ostringstream* differences) {
  if (got != want) {
    *differences << "\n  " << field << ": got " << got << ", want " << want;
  }
}

inline void ComparePose(const std::string& name, const v1::Pose2& got,
                        const Pose2& want, std::ostringstream* differences) {
  CompareValue(name + ".shoulder_angle", got.shoulder_angle(),
               want.shoulder_angle_rad, differences);
  CompareValue(name + ".elbow_angle", got.elbow_angle(), want.elbow_angle_rad,
               differences);
  CompareValue(name + ".elbow.x", got.elbow().x(), want.elbow.x, differences);
  CompareValue(name + ".elbow.y", got.elbow().y(), want.elbow.y, differences);
  CompareValue(name + ".end.x", got.end().x(), want.end.x, differences);
  CompareValue(name + ".end.y", got.end().y(), want.end.y, differences);
}

}  // namespace internal

// `got` is `want` field by field, bit for bit: outcome, pose, miss distance,
// other_pose (present exactly when `want` has one), stretch factor and soften
// distance. The failure names every field that differs.
inline ::testing::AssertionResult SameAnswer(const v1::SolveResponse& got,
                                             const Solution2& want) {
  std::ostringstream differences;
  differences.precision(17);
  if (got.outcome() != ProtoOutcome(want.outcome)) {
    differences << "\n  outcome: got " << v1::Outcome_Name(got.outcome())
                << ", want " << v1::Outcome_Name(ProtoOutcome(want.outcome));
  }
  internal::ComparePose("pose", got.pose(), want.pose, &differences);
  internal::CompareValue("miss_distance", got.miss_distance(),
                         want.miss_distance, &differences);
  if (got.has_other_pose() != want.has_other_pose) {
    differences << "\n  other_pose: "
                << (got.has_other_pose() ? "set" : "unset") << ", want "
                << (want.has_other_pose ? "set" : "unset");
  } else if (want.has_other_pose) {
    internal::ComparePose("other_pose", got.other_pose(), want.other_pose,
                          &differences);
  }
  internal::CompareValue("stretch_factor", got.stretch_factor(),
                         want.stretch_factor, &differences);
  internal::CompareValue("soften_distance", got.soften_distance(),
                         want.soften_distance, &differences);
  if (differences.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "the answer differs from the solver's:" << differences.str();
}

}  // namespace ik::testing

#endif  // IK_TESTS_EXPECTED_ANSWERS_H_
