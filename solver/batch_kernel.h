// The vectorised batch kernel behind SolveTwoBoneBatch, one build per
// instruction set, chosen at run time. Internal to the solver library: use
// SolveTwoBoneBatch; tests and benchmarks use this header to run each path.
#ifndef IK_SOLVER_BATCH_KERNEL_H_
#define IK_SOLVER_BATCH_KERNEL_H_

#include <cstddef>
#include <span>
#include <string_view>

#include "ik/two_bone_solver.h"

namespace ik::internal {

// The instruction sets the kernel is built for. kSse2 is the x86-64 baseline
// and always runs; the others run where the CPU has them.
enum class Isa { kSse2, kAvx2, kAvx512 };

// |(dx, dy)| from correctly rounded operations only, so that the scalar solver
// and every build of the kernel compute the same bits (libm's and libmvec's
// hypot differ by an ulp, and a target on a tolerance boundary must be
// classified alike), without overflow or underflow for any finite input:
// larger * sqrt(1 + (smaller / larger)^2), within 2 ulp of the true length.
inline double RobustDistance(double dx, double dy) {
  const double ax = dx < 0 ? -dx : dx, ay = dy < 0 ? -dy : dy;
  const double larger = ax > ay ? ax : ay;
  const double smaller = ax > ay ? ay : ax;
  const double ratio = larger > 0.0 ? smaller / larger : 0.0;
  return larger * __builtin_sqrt(1.0 + ratio * ratio);
}

// values[i] = value, unless `values` is empty: an output the caller did not
// ask for (BatchOutput, Batch3Output).
inline void StoreIfWanted(std::span<double> values, std::size_t i,
                          double value) {
  if (!values.empty()) values[i] = value;
}

std::string_view IsaName(Isa isa);
bool IsaSupported(Isa isa);
// The widest supported instruction set (what SolveTwoBoneBatch uses).
Isa BestIsa();

// SolveTwoBoneBatch's contract, computed with `isa`'s vector width. The loop
// is branch-free (every outcome's pose is formed, then selected), with
// libmvec's vector atan2 for the angles; end positions are each outcome's
// closed form (the target itself when reached), not forward kinematics of
// the angles. Agrees with SolveTwoBone to ~1e-15 relative (tested to 1e-12):
// outcomes are equal, angles and positions differ by a few ulps.
// Requires IsaSupported(isa).
void SolveBatchKernel(Isa isa, const Limb2& limb,
                      std::span<const double> target_x,
                      std::span<const double> target_y,
                      const SolveOptions& options, const BatchOutput& output);

}  // namespace ik::internal

#endif  // IK_SOLVER_BATCH_KERNEL_H_
