// Verify: the planar dispatcher between the rigid verifier and the
// reach-shaping checks.
#include "verify/verifier.h"

#include <string>

#include "absl/status/status.h"
#include "verify/geometry.h"
#include "verify/reach_shaping_checks.h"
#include "verify/rigid_verifier.h"

namespace ik::verify {

Report Verify(const VerifierOptions& options, const Case& c,
              const Claim& claim) {
  if (absl::Status valid = ValidateCase(c); !valid.ok()) {
    Report report;
    report.failures.push_back(
        {Check::kCaseValid, std::string(valid.message())});
    return report;
  }
  Case rigid = c;
  rigid.limits.reset();
  rigid.stretch = {};
  rigid.soften = 0.0;
  if (c.limits) {
    return VerifyWithLimits(options, rigid, *c.limits, claim);
  }
  if (c.stretch.enabled) {
    return VerifyWithStretch(options, rigid, c.stretch, claim);
  }
  if (c.soften != 0.0) {
    return VerifyWithSoften(options, rigid, c.soften, claim);
  }
  Report report = VerifyRigid(options, rigid, claim);
  CheckReachShapingOff(claim, report);
  return report;
}

}  // namespace ik::verify
