// How strictly the verifier judges: the minimiser's settings and the
// rounding and decision allowances every check shares.
#ifndef IK_VERIFY_VERIFIER_OPTIONS_H_
#define IK_VERIFY_VERIFIER_OPTIONS_H_

#include "verify/numerical_ik.h"

namespace ik::verify {

struct VerifierOptions {
  MinimizeOptions minimize;

  // Rounding allowance, in units of eps * scale, where scale is |root|_1 +
  // upper + lower for positions (+ d for distances to the target): doubles
  // carry positions to ~1e-16 of their magnitude and no better. Default 64
  // (~1.4e-14 relative).
  double rounding_factor = 64.0;

  // How close to the tolerance boundary the numerical optimum can decide,
  // relative to s + d: Levenberg-Marquardt converges slowly to a stretched or
  // folded optimum (the residual's Jacobian is singular there), so the best
  // miss can stand ~1e-12 (s + d) above the true minimum. Keep it >=
  // minimize.early_exit_relative_miss. Default 1e-12.
  double boundary_resolution = 1e-12;

  // Allowance for angles of the closed-form poses (stretched, folded,
  // at-root), radians. Default 1e-12.
  double angle_tolerance_rad = 1e-12;

  // REACHED answers must hit the target to rounding level, as the API says
  // ("~0 (rounding only) when reached"); false accepts any miss <= tol.
  // Default true.
  bool strict_reached = true;

  // Limits: how close to the slack kLimitSlackRad a candidate pose's
  // violation may be before the verifier calls the limit test undecided and
  // accepts either choice (its reached poses are numerical, good to ~1e-15
  // rad). Default 5e-13.
  double limit_decision_band_rad = 5e-13;
};

}  // namespace ik::verify

#endif  // IK_VERIFY_VERIFIER_OPTIONS_H_
