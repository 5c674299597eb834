// Shared pieces of the verifier's fault-injection tests (verifier_fault_test,
// verifier_3d_test, reach_shaping_checks_test): each fault plants one kind of
// error in a right answer, every fault runs with both Ceres engines, and the
// corrupted answer must fail the fault's named check.
#ifndef IK_VERIFY_FAULT_TEST_UTIL_H_
#define IK_VERIFY_FAULT_TEST_UTIL_H_

#include <cctype>
#include <string>
#include <tuple>

#include "gtest/gtest.h"
#include "verify/geometry.h"
#include "verify/numerical_ik.h"
#include "verify/report.h"
#include "verify/types.h"
#include "verify/verifier_options.h"

namespace ik::verify::fault_test {

// Both Ceres engines, to loop over ...
inline constexpr Engine kBothEngines[] = {Engine::kTinySolver,
                                          Engine::kCeresSolver};

// ... or for ::testing::Combine(faults, BothEngines()).
inline auto BothEngines() { return ::testing::ValuesIn(kBothEngines); }

// INSTANTIATE_TEST_SUITE_P's name generator for parameters with a `name`
// (a catalogue's NamedCase, NamedCase3).
struct ParamName {
  template <typename Param>
  std::string operator()(const ::testing::TestParamInfo<Param>& info) const {
    return info.param.name;
  }
};

// Default options but the engine.
inline VerifierOptions OptionsFor(Engine engine) {
  VerifierOptions options;
  options.minimize.engine = engine;
  return options;
}

// The test name of a fault with an engine: the fault's name with every
// character but letters and digits as '_', then "_tiny_solver" or
// "_ceres_solve".
inline std::string TestName(std::string fault_name, Engine engine) {
  for (char& ch : fault_name) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return fault_name +
         (engine == Engine::kTinySolver ? "_tiny_solver" : "_ceres_solve");
}

// INSTANTIATE_TEST_SUITE_P's name generator for Combine(faults, engines),
// where each fault has a `name`.
struct FaultAndEngineName {
  template <typename Fault>
  std::string operator()(
      const ::testing::TestParamInfo<std::tuple<Fault, Engine>>& info) const {
    return TestName(std::get<0>(info.param).name, std::get<1>(info.param));
  }
};

// A consistent pose of `c`'s limb: the angles and the elbow and end their
// forward kinematics give, so that only the angles can be wrong.
inline void SetAngles(const Case& c, Pose& pose, double shoulder_rad,
                      double elbow_rad) {
  const Pose fk = ForwardKinematics(c.limb, shoulder_rad, elbow_rad);
  pose.shoulder_angle_rad = shoulder_rad;
  pose.elbow_angle_rad = elbow_rad;
  pose.elbow = fk.elbow;
  pose.end = fk.end;
}

// The claim's miss distance as its pose's end gives it for `c`'s target.
inline void RecomputeMiss(const Case& c, Claim& claim) {
  claim.miss_distance = Distance(claim.pose.end, c.target);
}

// The claim moved to other angles, consistently: pose and miss distance.
inline void Repose(const Case& c, Claim& claim, double shoulder_rad,
                   double elbow_rad) {
  SetAngles(c, claim.pose, shoulder_rad, elbow_rad);
  RecomputeMiss(c, claim);
}

// The verdict on a corrupted answer: it fails `expected`, its brief report
// names that check, and every failure explains itself.
inline void ExpectFailsFor(const Report& report, Check expected) {
  EXPECT_FALSE(report.passed());
  EXPECT_TRUE(report.Failed(expected))
      << "expected check " << CheckName(expected) << ", got "
      << report.FullReport();
  EXPECT_NE(report.BriefReport().find(CheckName(expected)), std::string::npos)
      << report.BriefReport();
  for (const Failure& f : report.failures) {
    EXPECT_FALSE(f.message.empty()) << CheckName(f.check);
  }
}

}  // namespace ik::verify::fault_test

#endif  // IK_VERIFY_FAULT_TEST_UTIL_H_
