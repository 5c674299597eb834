// Conversion between the spatial ik.v1 messages (Vec3, Limb3, Solve3*) and
// the solver's domain types (ik/two_bone_3d.h).
//
// Conversions are total and do not validate: validate first
// (request_validation.h), then convert.
#ifndef IK_SERVER_PROTO_CONVERT_3D_H_
#define IK_SERVER_PROTO_CONVERT_3D_H_

#include "ik/reach_shaping.h"
#include "ik/two_bone_3d.h"
#include "ik/v1/ik.pb.h"
#include "server/service/proto_convert.h"

namespace ik::server {

Vec3 ToDomain(const v1::Vec3& v);
Limb3 ToDomain(const v1::Limb3& limb);
HingeLimits ToDomain(const v1::HingeLimits& limits);
// (Stretch converts with proto_convert.h's ToDomain.) elbow_limits are set
// only when the request has them.
Solve3Options ToSolve3Options(const v1::Solve3Request& request);
Solve3Options ToSolve3Options(const v1::Solve3BatchRequest& request);

void ToProto(Vec3 v, v1::Vec3* out);
void ToProto(const Solution3& solution, v1::Solve3Response* out);

}  // namespace ik::server

#endif  // IK_SERVER_PROTO_CONVERT_3D_H_
