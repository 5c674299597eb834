// Validation of ik.v1 requests before they reach the solver.
//
// Every check the solver's preconditions need happens here, so a request that
// passes can be solved without NaN or overflow. Failures are values, mapped
// one-to-one onto gRPC codes: INVALID_ARGUMENT for a bad field (the message
// names the field, the batch index where there is one, and the value, e.g.
// "limb.upper_length must be finite and > 0, got -1"), RESOURCE_EXHAUSTED for
// a batch over the server's limit.
#ifndef IK_SERVER_REQUEST_VALIDATION_H_
#define IK_SERVER_REQUEST_VALIDATION_H_

#include <cstddef>
#include <string>
#include <string_view>

#include "grpcpp/support/status.h"
#include "ik/v1/ik.pb.h"
#include "server/service/message_shapes.h"

namespace ik::server {

// Formats a double the way error messages show it: shortest round-trip form
// ("-1", "0.1", "1e+301", "nan", "-inf").
std::string FormatValue(double value);

// A batch of `count` entries of `shape` against its cap under `limits`
// (BindingCapOf): OK, or RESOURCE_EXHAUSTED naming the count, the shape's
// entries and the flag that binds ("batch of 101 targets exceeds the
// server's --max-batch of 100", "batch of 10001 chains exceeds the server's
// --max-chains of 10000"). Checked first by the batch validations below, and
// by the gRPC service on the count it reads from the wire before parsing a
// batch.
grpc::Status CheckBatchSize(std::size_t count, const BatchShape& shape,
                            const BatchLimits& limits);

// Checks a Solve (or one SolveStream) request. OK or INVALID_ARGUMENT.
// Besides limb, target, bend, tolerance and reference direction: limits (when
// set) each bound finite within [-pi, pi] and min <= max ("limits.elbow_min
// must be <= limits.elbow_max, got 1 > 0.5"); stretch.max_ratio finite and
// >= 1 when stretch.enabled (a disabled Stretch is ignored); soften in [0, 1]
// (NaN refused); and no two of limits, enabled stretch and soften > 0
// together ("limits cannot be combined with soften, got soften 0.2").
grpc::Status ValidateSolveRequest(const v1::SolveRequest& request);

// Checks a SolveBatch request: the limb, bend and tolerance as for Solve, the
// target arrays of equal length (OK when both are empty) with every value
// finite and bounded, limits, stretch and soften as for Solve, every
// answer_fields entry a known BatchAnswerField other than UNSPECIFIED and
// ELBOW ("answer_fields[1] must be one of ..., got 0"), and at most
// `limits.max_batch` targets (RESOURCE_EXHAUSTED).
grpc::Status ValidateSolveBatchRequest(const v1::SolveBatchRequest& request,
                                       const BatchLimits& limits);

// --- Spatial limb (Solve3*) -------------------------------------------------

// Checks a Solve3 (or one Solve3Stream) request: limb root, target and pole
// finite with magnitude <= 1e300, lengths finite and > 0, tolerance >= 0,
// stretch.max_ratio finite and >= 1 when stretch is enabled (a disabled
// Stretch is ignored), soften in [0, 1] and 0 when stretch is enabled;
// elbow_limits (when set) each bound finite within [0, pi] and min <= max
// ("elbow_limits.min_angle must be <= elbow_limits.max_angle, got 2 > 1"),
// and neither with enabled stretch nor with soften > 0, as limits in
// SolveRequest. OK or INVALID_ARGUMENT.
grpc::Status ValidateSolve3Request(const v1::Solve3Request& request);

// Checks a Solve3Batch request: the limb, pole, tolerance, stretch, soften
// and elbow_limits as for Solve3; target_x/y/z of equal length; pole_x/y/z all
// empty or all as long as target_x; every value finite and bounded (the message
// names the array and index); answer_fields as for SolveBatch, ELBOW allowed;
// at most `limits.max_batch` targets (RESOURCE_EXHAUSTED).
grpc::Status ValidateSolve3BatchRequest(const v1::Solve3BatchRequest& request,
                                        const BatchLimits& limits);

// --- Joint frames (SolveJoints*)
// ----------------------------------------------

// Checks a SolveJoints (or one SolveJointsStream) request. First each field
// on its own, naming the scalar: every coordinate of the three frames,
// target, pole and elbow_axis (when set) finite with magnitude <= 1e300
// ("root_joint.x_axis.y must be finite with magnitude <= 1e+300, got nan"),
// twist_angle finite, weight and end_rotation_weight (when set) and soften
// in [0, 1], tolerance as for Solve3, elbow_limits as for Solve3 (no
// stretch here), end_rotation (when set) finite. Then the solver's own
// checks of the chain (ik::ValidateJointsRequest, ik/two_bone_joints.h):
// invertible frames, non-zero bones, a rigid elbow_joint, a non-zero hinge
// parallel to neither bone, an end_rotation with a uniformly scaled
// end_joint, the chain within range in root coordinates. OK or
// INVALID_ARGUMENT naming the field and the value.
grpc::Status ValidateSolveJointsRequest(const v1::SolveJointsRequest& request);

// Checks a SolveJointsBatch request: at most min(`limits.max_batch`,
// `limits.max_chains`) chains (RESOURCE_EXHAUSTED "batch of 10001 chains
// exceeds the server's --max-chains of 10000", or --max-batch when that is
// the smaller), then each chain as ValidateSolveJointsRequest, the first bad
// one named ("chains[3].weight must be in [0, 1], got 2").
grpc::Status ValidateSolveJointsBatchRequest(
    const v1::SolveJointsBatchRequest& request, const BatchLimits& limits);

}  // namespace ik::server

#endif  // IK_SERVER_REQUEST_VALIDATION_H_
