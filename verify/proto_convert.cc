// Proto <-> verifier conversions.
#include "verify/proto_convert.h"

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
  return claim;
}

v1::SolveBatchRequest ToBatchRequest(const Limb& limb, Bend bend,
                                     double tolerance,
                                     std::span<const Vec2> targets) {
  v1::SolveBatchRequest request;
  LimbToProto(limb, request.mutable_limb());
  request.set_bend(ToProto(bend));
  request.set_tolerance(tolerance);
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
  return r.y == 0.0 && r.x >= 0.0;
}

}  // namespace ik::verify
