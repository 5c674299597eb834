// Conversion between the joint-frame ik.v1 messages (Frame3, Quat,
// SolveJoints*) and the solver's (ik/two_bone_joints.h).
//
// Conversions are total and do not validate: validate first
// (request_validation.h), then convert.
#ifndef IK_SERVER_PROTO_CONVERT_JOINTS_H_
#define IK_SERVER_PROTO_CONVERT_JOINTS_H_

#include "ik/two_bone_joints.h"
#include "ik/v1/ik.pb.h"

namespace ik::server {

Frame3 ToDomain(const v1::Frame3& frame);
Quat ToDomain(const v1::Quat& q);
// As ik.proto's defaults: an unset elbow_axis is +z, an unset weight or
// end_rotation_weight 1, an unset end_rotation or elbow_limits none. A set
// message is taken as it is (an elbow_axis set to (0, 0, 0) is zero, and
// refused by validation).
JointsRequest ToDomain(const v1::SolveJointsRequest& request);

void ToProto(const Frame3& frame, v1::Frame3* out);
void ToProto(const Quat& q, v1::Quat* out);
void ToProto(const JointsSolution& solution, v1::SolveJointsResponse* out);

}  // namespace ik::server

#endif  // IK_SERVER_PROTO_CONVERT_JOINTS_H_
