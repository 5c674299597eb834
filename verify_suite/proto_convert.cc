// Proto <-> verifier conversions.
#include "verify_suite/proto_convert.h"

namespace ik::verify {
namespace {

Pose PoseFromProto(const v1::Pose2& p) {
  Pose pose;
  pose.shoulder_angle_rad = p.shoulder_angle();
  pose.elbow_angle_rad = p.elbow_angle();
  pose.elbow = Vec2{p.elbow().x(), p.elbow().y()};
  pose.end = {p.end().x(), p.end().y()};
  return pose;
}

void LimbToProto(const Limb& limb, v1::Limb2* out) {
  out->mutable_root()->set_x(limb.root.x);
  out->mutable_root()->set_y(limb.root.y);
  out->set_upper_length(limb.upper_length);
  out->set_lower_length(limb.lower_length);
}

Limb LimbFromProto(const v1::Limb2& limb) {
  return {{limb.root().x(), limb.root().y()},
          limb.upper_length(),
          limb.lower_length()};
}

v1::Vec3 Vec3ToProto(const Vec3& v) {
  v1::Vec3 out;
  out.set_x(v.x);
  out.set_y(v.y);
  out.set_z(v.z);
  return out;
}

Vec3 Vec3FromProto(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

void StretchToProto(const StretchSpec& stretch, v1::Stretch* out) {
  out->set_enabled(stretch.enabled);
  out->set_max_ratio(stretch.max_ratio);
}

void HingeLimitsToProto(const HingeLimits& limits, v1::HingeLimits* out) {
  out->set_min_angle(limits.min_angle_rad);
  out->set_max_angle(limits.max_angle_rad);
}

HingeLimits HingeLimitsFromProto(const v1::HingeLimits& limits) {
  return {limits.min_angle(), limits.max_angle()};
}

StretchSpec StretchFromProto(const v1::Stretch& stretch) {
  return {stretch.enabled(), stretch.max_ratio()};
}

void FrameToProto(const Frame3& f, v1::Frame3* out) {
  *out->mutable_x_axis() = Vec3ToProto(f.x_axis);
  *out->mutable_y_axis() = Vec3ToProto(f.y_axis);
  *out->mutable_z_axis() = Vec3ToProto(f.z_axis);
  *out->mutable_origin() = Vec3ToProto(f.origin);
}

Frame3 FrameFromProto(const v1::Frame3& f) {
  return {Vec3FromProto(f.x_axis()), Vec3FromProto(f.y_axis()),
          Vec3FromProto(f.z_axis()), Vec3FromProto(f.origin())};
}

void QuatToProto(const Quat& q, v1::Quat* out) {
  out->set_x(q.x);
  out->set_y(q.y);
  out->set_z(q.z);
  out->set_w(q.w);
}

Quat QuatFromProto(const v1::Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }

}  // namespace

Outcome FromProto(v1::Outcome outcome) {
  switch (outcome) {
    case v1::REACHED:
      return Outcome::kReached;
    case v1::REACHED_SINGULAR:
      return Outcome::kReachedSingular;
    case v1::TOO_FAR:
      return Outcome::kTooFar;
    case v1::TOO_CLOSE:
      return Outcome::kTooClose;
    case v1::TARGET_AT_ROOT:
      return Outcome::kTargetAtRoot;
    case v1::LIMITED:
      return Outcome::kLimited;
    default:
      return Outcome::kUnspecified;
  }
}

v1::Outcome ToProto(Outcome outcome) {
  switch (outcome) {
    case Outcome::kReached:
      return v1::REACHED;
    case Outcome::kReachedSingular:
      return v1::REACHED_SINGULAR;
    case Outcome::kTooFar:
      return v1::TOO_FAR;
    case Outcome::kTooClose:
      return v1::TOO_CLOSE;
    case Outcome::kTargetAtRoot:
      return v1::TARGET_AT_ROOT;
    case Outcome::kLimited:
      return v1::LIMITED;
    case Outcome::kUnspecified:
      break;
  }
  return v1::OUTCOME_UNSPECIFIED;
}

Bend FromProto(v1::Bend bend) {
  return bend == v1::BEND_NEGATIVE ? Bend::kNegative : Bend::kPositive;
}

v1::Bend ToProto(Bend bend) {
  return bend == Bend::kNegative ? v1::BEND_NEGATIVE : v1::BEND_POSITIVE;
}

v1::SolveRequest ToSolveRequest(const Case& c) {
  v1::SolveRequest request;
  LimbToProto(c.limb, request.mutable_limb());
  request.mutable_target()->set_x(c.target.x);
  request.mutable_target()->set_y(c.target.y);
  request.set_bend(ToProto(c.bend));
  request.set_tolerance(c.tolerance);
  request.mutable_reference_direction()->set_x(c.reference_direction.x);
  request.mutable_reference_direction()->set_y(c.reference_direction.y);
  if (c.limits) {
    v1::JointLimits* limits = request.mutable_limits();
    limits->set_shoulder_min(c.limits->shoulder_min_rad);
    limits->set_shoulder_max(c.limits->shoulder_max_rad);
    limits->set_elbow_min(c.limits->elbow_min_rad);
    limits->set_elbow_max(c.limits->elbow_max_rad);
  }
  if (c.stretch.enabled) StretchToProto(c.stretch, request.mutable_stretch());
  request.set_soften(c.soften);
  return request;
}

Case CaseFromRequest(const v1::SolveRequest& request) {
  Case c;
  c.limb = LimbFromProto(request.limb());
  c.target = {request.target().x(), request.target().y()};
  c.bend = FromProto(request.bend());
  c.tolerance = request.tolerance();
  c.reference_direction = {request.reference_direction().x(),
                           request.reference_direction().y()};
  if (request.has_limits()) {
    const v1::JointLimits& limits = request.limits();
    c.limits = JointLimits{limits.shoulder_min(), limits.shoulder_max(),
                           limits.elbow_min(), limits.elbow_max()};
  }
  c.stretch = StretchFromProto(request.stretch());
  c.soften = request.soften();
  return c;
}

Claim ClaimFromResponse(const v1::SolveResponse& response) {
  Claim claim;
  claim.outcome = FromProto(response.outcome());
  claim.pose = PoseFromProto(response.pose());
  claim.miss_distance = response.miss_distance();
  claim.reports_other_pose = true;
  if (response.has_other_pose()) {
    claim.other_pose = PoseFromProto(response.other_pose());
  }
  // proto3 cannot tell an unset double from 0, and 0 is never a valid
  // factor (>= 1): a server that predates stretch leaves it 0, which counts as
  // not carried (checked only when the case stretches).
  if (response.stretch_factor() != 0.0) {
    claim.stretch_factor = response.stretch_factor();
  }
  claim.soften_distance = response.soften_distance();
  return claim;
}

v1::SolveBatchRequest ToBatchRequest(const Limb& limb, Bend bend,
                                     double tolerance,
                                     std::span<const Vec2> targets) {
  v1::SolveBatchRequest request;
  LimbToProto(limb, request.mutable_limb());
  request.set_bend(ToProto(bend));
  request.set_tolerance(tolerance);
  for (const v1::BatchAnswerField field :
       {v1::BATCH_ANSWER_FIELD_ANGLES, v1::BATCH_ANSWER_FIELD_END,
        v1::BATCH_ANSWER_FIELD_MISS_DISTANCE}) {
    request.add_answer_fields(field);
  }
  request.mutable_target_x()->Reserve(static_cast<int>(targets.size()));
  request.mutable_target_y()->Reserve(static_cast<int>(targets.size()));
  for (const Vec2& t : targets) {
    request.add_target_x(t.x);
    request.add_target_y(t.y);
  }
  return request;
}

Case CaseFromBatch(const v1::SolveBatchRequest& request, std::size_t index) {
  const int i = static_cast<int>(index);
  Case c;
  c.limb = LimbFromProto(request.limb());
  c.target = {request.target_x(i), request.target_y(i)};
  c.bend = FromProto(request.bend());
  c.tolerance = request.tolerance();
  c.reference_direction = {1.0, 0.0};
  return c;
}

std::optional<Claim> ClaimFromBatch(const v1::SolveBatchResponse& response,
                                    std::size_t index) {
  const int i = static_cast<int>(index);
  if (i >= response.outcome_size() || i >= response.shoulder_angle_size() ||
      i >= response.elbow_angle_size() || i >= response.miss_distance_size() ||
      i >= response.end_x_size() || i >= response.end_y_size()) {
    return std::nullopt;
  }
  Claim claim;
  claim.outcome = FromProto(response.outcome(i));
  claim.pose.shoulder_angle_rad = response.shoulder_angle(i);
  claim.pose.elbow_angle_rad = response.elbow_angle(i);
  claim.pose.end = {response.end_x(i), response.end_y(i)};
  claim.miss_distance = response.miss_distance(i);
  return claim;
}

bool BatchCompatible(const Case& c) {
  const Vec2 r = c.reference_direction;
  return r.y == 0.0 && r.x >= 0.0 && !c.limits && !c.stretch.enabled &&
         c.soften == 0.0;
}

v1::Solve3Request ToSolve3Request(const Case3& c) {
  v1::Solve3Request request;
  request.mutable_limb()->mutable_root()->CopyFrom(Vec3ToProto(c.limb.root));
  request.mutable_limb()->set_upper_length(c.limb.upper_length);
  request.mutable_limb()->set_lower_length(c.limb.lower_length);
  request.mutable_target()->CopyFrom(Vec3ToProto(c.target));
  request.mutable_pole()->CopyFrom(Vec3ToProto(c.pole));
  request.set_tolerance(c.tolerance);
  if (c.stretch.enabled) StretchToProto(c.stretch, request.mutable_stretch());
  request.set_soften(c.soften);
  if (c.elbow_limits) {
    HingeLimitsToProto(*c.elbow_limits, request.mutable_elbow_limits());
  }
  return request;
}

Case3 Case3FromRequest(const v1::Solve3Request& request) {
  Case3 c;
  c.limb.root = Vec3FromProto(request.limb().root());
  c.limb.upper_length = request.limb().upper_length();
  c.limb.lower_length = request.limb().lower_length();
  c.target = Vec3FromProto(request.target());
  c.pole = Vec3FromProto(request.pole());
  c.tolerance = request.tolerance();
  c.stretch = StretchFromProto(request.stretch());
  c.soften = request.soften();
  if (request.has_elbow_limits()) {
    c.elbow_limits = HingeLimitsFromProto(request.elbow_limits());
  }
  return c;
}

Claim3 Claim3FromResponse(const v1::Solve3Response& response) {
  Claim3 claim;
  claim.outcome = FromProto(response.outcome());
  claim.elbow = Vec3FromProto(response.elbow());
  claim.end = Vec3FromProto(response.end());
  claim.elbow_angle_rad = response.elbow_angle();
  claim.bend_normal = Vec3FromProto(response.bend_normal());
  claim.miss_distance = response.miss_distance();
  if (response.stretch_factor() != 0.0) {
    claim.stretch_factor = response.stretch_factor();
  }
  claim.soften_distance = response.soften_distance();
  return claim;
}

v1::SolveJointsRequest ToSolveJointsRequest(const JointsCase& c) {
  v1::SolveJointsRequest request;
  FrameToProto(c.root_joint, request.mutable_root_joint());
  FrameToProto(c.elbow_joint, request.mutable_elbow_joint());
  FrameToProto(c.end_joint, request.mutable_end_joint());
  *request.mutable_target() = Vec3ToProto(c.target);
  *request.mutable_pole() = Vec3ToProto(c.pole);
  *request.mutable_elbow_axis() = Vec3ToProto(c.elbow_axis);
  request.set_twist_angle(c.twist_angle_rad);
  request.set_weight(c.weight);
  request.set_soften(c.soften);
  request.set_tolerance(c.tolerance);
  if (c.elbow_limits) {
    HingeLimitsToProto(*c.elbow_limits, request.mutable_elbow_limits());
  }
  if (c.end_rotation)
    QuatToProto(*c.end_rotation, request.mutable_end_rotation());
  request.set_end_rotation_weight(c.end_rotation_weight);
  return request;
}

JointsCase JointsCaseFromRequest(const v1::SolveJointsRequest& request) {
  JointsCase c;
  c.root_joint = FrameFromProto(request.root_joint());
  c.elbow_joint = FrameFromProto(request.elbow_joint());
  c.end_joint = FrameFromProto(request.end_joint());
  c.target = Vec3FromProto(request.target());
  c.pole = Vec3FromProto(request.pole());
  if (request.has_elbow_axis()) {
    c.elbow_axis = Vec3FromProto(request.elbow_axis());
  }
  c.twist_angle_rad = request.twist_angle();
  c.weight = request.has_weight() ? request.weight() : 1.0;
  c.soften = request.soften();
  c.tolerance = request.tolerance();
  if (request.has_elbow_limits()) {
    c.elbow_limits = HingeLimitsFromProto(request.elbow_limits());
  }
  if (request.has_end_rotation()) {
    c.end_rotation = QuatFromProto(request.end_rotation());
  }
  c.end_rotation_weight =
      request.has_end_rotation_weight() ? request.end_rotation_weight() : 1.0;
  return c;
}

JointsClaim JointsClaimFromResponse(const v1::SolveJointsResponse& response) {
  JointsClaim claim;
  claim.outcome = FromProto(response.outcome());
  claim.root_correction = QuatFromProto(response.root_correction());
  claim.elbow_correction = QuatFromProto(response.elbow_correction());
  claim.end_correction = QuatFromProto(response.end_correction());
  claim.elbow = Vec3FromProto(response.elbow());
  claim.end = Vec3FromProto(response.end());
  claim.elbow_angle_rad = response.elbow_angle();
  claim.miss_distance = response.miss_distance();
  claim.soften_distance = response.soften_distance();
  claim.root_joint = FrameFromProto(response.root_joint());
  claim.elbow_joint = FrameFromProto(response.elbow_joint());
  claim.end_joint = FrameFromProto(response.end_joint());
  return claim;
}

}  // namespace ik::verify
