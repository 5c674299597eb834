// Conversion between ik.v1 messages and solver types.
#include "server/service/proto_convert.h"

namespace ik::server {

static_assert(static_cast<int>(Outcome::kReached) == v1::REACHED);
static_assert(static_cast<int>(Outcome::kReachedSingular) ==
              v1::REACHED_SINGULAR);
static_assert(static_cast<int>(Outcome::kTooFar) == v1::TOO_FAR);
static_assert(static_cast<int>(Outcome::kTooClose) == v1::TOO_CLOSE);
static_assert(static_cast<int>(Outcome::kTargetAtRoot) == v1::TARGET_AT_ROOT);
static_assert(static_cast<int>(Outcome::kLimited) == v1::LIMITED);
static_assert(kOutcomeSlots == v1::Outcome_ARRAYSIZE);

Vec2 ToDomain(const v1::Vec2& v) { return {v.x(), v.y()}; }

Limb2 ToDomain(const v1::Limb2& limb) {
  return {ToDomain(limb.root()), limb.upper_length(), limb.lower_length()};
}

Bend ToDomain(v1::Bend bend) {
  return bend == v1::BEND_NEGATIVE ? Bend::kNegative : Bend::kPositive;
}

JointLimits ToDomain(const v1::JointLimits& limits) {
  return {.shoulder_min_rad = limits.shoulder_min(),
          .shoulder_max_rad = limits.shoulder_max(),
          .elbow_min_rad = limits.elbow_min(),
          .elbow_max_rad = limits.elbow_max()};
}

StretchOptions ToDomain(const v1::Stretch& stretch) {
  // A disabled Stretch is ignored: its max_ratio is not validated either.
  if (!stretch.enabled()) return {};
  return {.enabled = true, .max_ratio = stretch.max_ratio()};
}

namespace {

// The planar options the single and the batch request spell alike.
template <typename Request>
SolveOptions PlanarOptions(const Request& request) {
  SolveOptions options = ReachShapingOptions<SolveOptions>(request);
  options.bend = ToDomain(request.bend());
  if (request.has_limits()) options.limits = ToDomain(request.limits());
  return options;
}

}  // namespace

SolveOptions ToSolveOptions(const v1::SolveRequest& request) {
  SolveOptions options = PlanarOptions(request);
  options.reference_direction = ToDomain(request.reference_direction());
  return options;
}

// A batch has no reference direction: +x.
SolveOptions ToSolveOptions(const v1::SolveBatchRequest& request) {
  return PlanarOptions(request);
}

void ToProto(Vec2 v, v1::Vec2* out) {
  out->set_x(v.x);
  out->set_y(v.y);
}

void ToProto(const Pose2& pose, v1::Pose2* out) {
  out->set_shoulder_angle(pose.shoulder_angle_rad);
  out->set_elbow_angle(pose.elbow_angle_rad);
  ToProto(pose.elbow, out->mutable_elbow());
  ToProto(pose.end, out->mutable_end());
}

v1::Outcome ToProto(Outcome outcome) {
  return static_cast<v1::Outcome>(outcome);
}

void ToProto(const Solution2& solution, v1::SolveResponse* out) {
  out->set_outcome(ToProto(solution.outcome));
  ToProto(solution.pose, out->mutable_pose());
  out->set_miss_distance(solution.miss_distance);
  if (solution.has_other_pose) {
    ToProto(solution.other_pose, out->mutable_other_pose());
  } else {
    out->clear_other_pose();
  }
  out->set_stretch_factor(solution.stretch_factor);
  out->set_soften_distance(solution.soften_distance);
}

std::span<double> Packed(google::protobuf::RepeatedField<double>* field,
                         std::size_t n) {
  field->Resize(static_cast<int>(n), 0.0);
  return {field->mutable_data(), n};
}

std::span<const double> View(
    const google::protobuf::RepeatedField<double>& field) {
  return {field.data(), static_cast<std::size_t>(field.size())};
}

}  // namespace ik::server
