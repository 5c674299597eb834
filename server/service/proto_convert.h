// Conversion between ik.v1 protobuf messages and the solver's domain types.
//
// Conversions are total and do not validate: validate first
// (request_validation.h), then convert.
#ifndef IK_SERVER_PROTO_CONVERT_H_
#define IK_SERVER_PROTO_CONVERT_H_

#include <cstddef>
#include <span>

#include "ik/two_bone_solver.h"
#include "ik/types.h"
#include "ik/v1/ik.pb.h"

namespace ik::server {

Vec2 ToDomain(const v1::Vec2& v);
Limb2 ToDomain(const v1::Limb2& limb);
// BEND_UNSPECIFIED means positive.
Bend ToDomain(v1::Bend bend);
JointLimits ToDomain(const v1::JointLimits& limits);
// A disabled Stretch converts to the default (off) StretchOptions.
StretchOptions ToDomain(const v1::Stretch& stretch);
// Tolerance, stretch and soften, which every solve request spells alike
// (planar and spatial, single and batch), into the solver's `Options`
// (SolveOptions or Solve3Options); the rest keeps its defaults.
template <typename Options, typename Request>
Options ReachShapingOptions(const Request& request) {
  Options options;
  options.tolerance = request.tolerance();
  options.stretch = ToDomain(request.stretch());
  options.soften = request.soften();
  return options;
}
// The reference direction defaults to +x (the solver treats (0,0) as +x).
// Limits are set only when the request has them; stretch and soften copied.
SolveOptions ToSolveOptions(const v1::SolveRequest& request);
SolveOptions ToSolveOptions(const v1::SolveBatchRequest& request);

void ToProto(Vec2 v, v1::Vec2* out);
void ToProto(const Pose2& pose, v1::Pose2* out);
v1::Outcome ToProto(Outcome outcome);
// Fills `out` from a solution; other_pose is set only when the solution has
// one.
void ToProto(const Solution2& solution, v1::SolveResponse* out);

// Packed repeated doubles as spans, so the batch solvers read requests and
// write answers in place: Packed resizes `field` to `n` (zeros) and returns
// its storage; View returns a read-only view of `field`.
std::span<double> Packed(google::protobuf::RepeatedField<double>* field,
                         std::size_t n);
std::span<const double> View(
    const google::protobuf::RepeatedField<double>& field);

}  // namespace ik::server

#endif  // IK_SERVER_PROTO_CONVERT_H_
