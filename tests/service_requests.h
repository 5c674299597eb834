// Test support: requests that the service tests over gRPC and over the HTTP
// gateway both send, built in one place so both send the same ones.
#ifndef IK_TESTS_SERVICE_REQUESTS_H_
#define IK_TESTS_SERVICE_REQUESTS_H_

#include <cstddef>

#include "ik/v1/ik.pb.h"

namespace ik::testing {

// The planar limb of the service tests: upper 104, lower 185, rooted at
// (1.5, -2).
void FillPlanarLimb(v1::Limb2* limb);

// A Solve request for that limb: target (x, y), `bend`.
v1::SolveRequest PlanarRequest(double x, double y,
                               v1::Bend bend = v1::BEND_POSITIVE);

// Sets all three coordinates of `out`.
void SetVec3(v1::Vec3* out, double x, double y, double z);

// A Solve3Batch of `n` targets for the 104/185 limb rooted at
// (1.5, -2, 0.5): targets spread around the root on every side (reached,
// too far and too close among them), the shared pole (0, 0, 80), and, when
// `per_target_poles`, a pole per target as well. Deterministic.
v1::Solve3BatchRequest SpreadSolve3Batch(std::size_t n, bool per_target_poles);

// A SolveJoints request for the 104/185 chain as a skeleton holds it,
// straight along +x: three frames with the identity rotation, the root at
// the origin, the elbow at (104, 0, 0), the end at (289, 0, 0); the hinge
// unset (+z), the target (225, 0, 0), the pole (0, 100, 0). Its answer is
// the 104/185/225 triangle in the plane z = 0 (root angle 54.4412 degrees,
// interior elbow angle 98.3439 degrees), the elbow toward +y.
v1::SolveJointsRequest StraightArmJointsRequest();

// A SolveJointsBatch of `n` StraightArmJointsRequest chains whose targets
// and poles spread around the root on every side (reached, too far and too
// close among them), and, when `every_option`, every optional field set
// (elbow_axis, twist_angle, weight, tolerance, elbow_limits, end_rotation,
// end_rotation_weight; soften cannot be, with elbow_limits). Deterministic.
v1::SolveJointsBatchRequest SpreadSolveJointsBatch(std::size_t n,
                                                   bool every_option);

}  // namespace ik::testing

#endif  // IK_TESTS_SERVICE_REQUESTS_H_
