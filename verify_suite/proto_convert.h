// Conversions between the API's messages (ik/v1/ik.proto) and the verifier's
// own types, for checking answers that arrive over gRPC.
//
// Total and non-validating: a request with a bad field converts to a case
// that ValidateCase rejects; an answer with missing or unknown values
// converts to a claim that fails the matching check.
#ifndef IK_VERIFY_SUITE_PROTO_CONVERT_H_
#define IK_VERIFY_SUITE_PROTO_CONVERT_H_

#include <cstddef>
#include <optional>
#include <span>

#include "ik/v1/ik.pb.h"
#include "verify/types.h"

namespace ik::verify {

Outcome FromProto(v1::Outcome outcome);  // unknown values -> kUnspecified
v1::Outcome ToProto(Outcome outcome);
// BEND_UNSPECIFIED (and unknown values) mean positive, as in the API.
Bend FromProto(v1::Bend bend);
v1::Bend ToProto(Bend bend);

// The request a user would send for `c`, and back. An unset reference
// direction is (0, 0), which the API reads as +x.
v1::SolveRequest ToSolveRequest(const Case& c);
Case CaseFromRequest(const v1::SolveRequest& request);

// The claim a Solve/SolveStream response makes (it can carry other_pose). A
// stretch_factor of 0 (proto3's unset; never a valid factor) is not carried.
Claim ClaimFromResponse(const v1::SolveResponse& response);

// One SolveBatch request for `targets` on one limb, bend and tolerance (the
// API fixes the batch reference direction at +x), asking (answer_fields) for
// the arrays ClaimFromBatch reads: angles, end and miss distance.
v1::SolveBatchRequest ToBatchRequest(const Limb& limb, Bend bend,
                                     double tolerance,
                                     std::span<const Vec2> targets);
// Entry `index` of a batch, as a case (reference direction +x). Requires
// index < min(target_x_size(), target_y_size()).
Case CaseFromBatch(const v1::SolveBatchRequest& request, std::size_t index);
// Entry `index` of a batch answer, as a claim (no elbow position, no other
// pose); nullopt when any of the response's arrays is too short for it.
std::optional<Claim> ClaimFromBatch(const v1::SolveBatchResponse& response,
                                    std::size_t index);

// True when the API would answer `c` the same through SolveBatch: its
// reference direction is +x or (0, 0), the only one a batch can carry, and it
// has no limits, stretch or soften (the runner's batch path does not send
// them yet).
bool BatchCompatible(const Case& c);

// Solve3: the request for a spatial case, and back; the claim a Solve3 or
// Solve3Stream response makes (stretch_factor 0 = not carried, as above).
v1::Solve3Request ToSolve3Request(const Case3& c);
Case3 Case3FromRequest(const v1::Solve3Request& request);
Claim3 Claim3FromResponse(const v1::Solve3Response& response);

// SolveJoints: the request for a joint-frame case, and back (an unset weight
// or end_rotation_weight is 1, an unset elbow_axis +z, unset limits and end
// rotation none, as the API reads them); the claim a SolveJoints response
// (or one entry of SolveJointsBatch) makes.
v1::SolveJointsRequest ToSolveJointsRequest(const JointsCase& c);
JointsCase JointsCaseFromRequest(const v1::SolveJointsRequest& request);
JointsClaim JointsClaimFromResponse(const v1::SolveJointsResponse& response);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_PROTO_CONVERT_H_
