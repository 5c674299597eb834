// Answers from SolveTwoBone, SolveTwoBoneBatch, SolveTwoBone3 and
// SolveTwoBoneJoints, in process.
#include "verify_suite/in_process_source.h"

#include <string>
#include <vector>

#include "ik/two_bone_3d.h"
#include "ik/two_bone_joints.h"
#include "ik/two_bone_solver.h"
#include "verify_suite/batch_grouping.h"

namespace ik::verify {
namespace {

Outcome FromSolver(ik::Outcome outcome) {
  switch (outcome) {
    case ik::Outcome::kReached:
      return Outcome::kReached;
    case ik::Outcome::kReachedSingular:
      return Outcome::kReachedSingular;
    case ik::Outcome::kTooFar:
      return Outcome::kTooFar;
    case ik::Outcome::kTooClose:
      return Outcome::kTooClose;
    case ik::Outcome::kTargetAtRoot:
      return Outcome::kTargetAtRoot;
    case ik::Outcome::kLimited:
      return Outcome::kLimited;
  }
  return Outcome::kUnspecified;
}

ik::Limb2 ToSolver(const Limb& limb) {
  return {{limb.root.x, limb.root.y}, limb.upper_length, limb.lower_length};
}

ik::SolveOptions SolverOptions(const Case& c) {
  ik::SolveOptions o;
  o.bend =
      c.bend == Bend::kNegative ? ik::Bend::kNegative : ik::Bend::kPositive;
  o.tolerance = c.tolerance;
  o.reference_direction = {c.reference_direction.x, c.reference_direction.y};
  if (c.limits) {
    o.limits =
        ik::JointLimits{c.limits->shoulder_min_rad, c.limits->shoulder_max_rad,
                        c.limits->elbow_min_rad, c.limits->elbow_max_rad};
  }
  o.stretch = {c.stretch.enabled, c.stretch.max_ratio};
  o.soften = c.soften;
  return o;
}

ik::Vec3 ToSolver(const Vec3& v) { return {v.x, v.y, v.z}; }
ik::HingeLimits ToSolver(const HingeLimits& l) {
  return {l.min_angle_rad, l.max_angle_rad};
}
Vec3 FromSolver(const ik::Vec3& v) { return {v.x, v.y, v.z}; }

Pose FromSolver(const ik::Pose2& p) {
  Pose pose;
  pose.shoulder_angle_rad = p.shoulder_angle_rad;
  pose.elbow_angle_rad = p.elbow_angle_rad;
  pose.elbow = Vec2{p.elbow.x, p.elbow.y};
  pose.end = {p.end.x, p.end.y};
  return pose;
}

class InProcess : public AnswerSource {
 public:
  std::string Describe() const override { return "in-process"; }

  absl::Status Answer(std::vector<CaseResult>& results,
                      const ProgressFn& progress) override {
    MarkBatchSkipped(results);
    for (std::size_t i = 0; i < results.size(); ++i) {
      PathResult r;
      r.answered = true;
      if (results[i].case_joints) {
        r.path = Path::kSolveJoints;
        r.claim_joints = AnalyticClaimJoints(*results[i].case_joints);
      } else if (results[i].case_3d) {
        r.path = Path::kSolve3;
        r.claim_3d = AnalyticClaim3(*results[i].case_3d);
      } else {
        r.path = Path::kSolve;
        r.claim = AnalyticClaim(results[i].named.c);
      }
      results[i].paths.push_back(r);
      if (progress && i % kProgressEveryCases == 0) {
        progress("Solve", i, results.size());
      }
    }
    for (const auto& [key, indices] : GroupForBatch(results)) {
      const Case& first = results[indices[0]].named.c;
      const std::size_t n = indices.size();
      std::vector<double> x(n), y(n), shoulder(n), elbow(n), miss(n), ex(n),
          ey(n);
      std::vector<ik::Outcome> outcome(n);
      for (std::size_t k = 0; k < n; ++k) {
        x[k] = results[indices[k]].named.c.target.x;
        y[k] = results[indices[k]].named.c.target.y;
      }
      ik::SolveOptions options = SolverOptions(first);
      options.reference_direction = {1.0, 0.0};
      ik::SolveTwoBoneBatch(ToSolver(first.limb), x, y, options,
                            {outcome, shoulder, elbow, miss, ex, ey});
      for (std::size_t k = 0; k < n; ++k) {
        PathResult r;
        r.path = Path::kBatch;
        r.answered = true;
        r.claim.outcome = FromSolver(outcome[k]);
        r.claim.pose.shoulder_angle_rad = shoulder[k];
        r.claim.pose.elbow_angle_rad = elbow[k];
        r.claim.pose.end = {ex[k], ey[k]};
        r.claim.miss_distance = miss[k];
        results[indices[k]].paths.push_back(r);
      }
    }
    return absl::OkStatus();
  }
};

}  // namespace

Claim AnalyticClaim(const Case& c) {
  const ik::Solution2 s = ik::SolveTwoBone(
      ToSolver(c.limb), {c.target.x, c.target.y}, SolverOptions(c));
  Claim claim;
  claim.outcome = FromSolver(s.outcome);
  claim.pose = FromSolver(s.pose);
  claim.miss_distance = s.miss_distance;
  claim.reports_other_pose = true;
  if (s.has_other_pose) claim.other_pose = FromSolver(s.other_pose);
  claim.stretch_factor = s.stretch_factor;
  claim.soften_distance = s.soften_distance;
  return claim;
}

Claim3 AnalyticClaim3(const Case3& c) {
  ik::Solve3Options options;
  options.tolerance = c.tolerance;
  options.stretch = {c.stretch.enabled, c.stretch.max_ratio};
  options.soften = c.soften;
  if (c.elbow_limits) options.elbow_limits = ToSolver(*c.elbow_limits);
  const ik::Solution3 s = ik::SolveTwoBone3(
      {ToSolver(c.limb.root), c.limb.upper_length, c.limb.lower_length},
      ToSolver(c.target), ToSolver(c.pole), options);
  Claim3 claim;
  claim.outcome = FromSolver(s.outcome);
  claim.elbow = FromSolver(s.elbow);
  claim.end = FromSolver(s.end);
  claim.elbow_angle_rad = s.elbow_angle_rad;
  claim.bend_normal = FromSolver(s.bend_normal);
  claim.miss_distance = s.miss_distance;
  claim.stretch_factor = s.stretch_factor;
  claim.soften_distance = s.soften_distance;
  return claim;
}

ik::Frame3 ToSolver(const Frame3& f) {
  return {ToSolver(f.x_axis), ToSolver(f.y_axis), ToSolver(f.z_axis),
          ToSolver(f.origin)};
}
Frame3 FromSolver(const ik::Frame3& f) {
  return {FromSolver(f.x_axis), FromSolver(f.y_axis), FromSolver(f.z_axis),
          FromSolver(f.origin)};
}
ik::Quat ToSolver(const Quat& q) { return {q.x, q.y, q.z, q.w}; }
Quat FromSolver(const ik::Quat& q) { return {q.x, q.y, q.z, q.w}; }

JointsClaim AnalyticClaimJoints(const JointsCase& c) {
  ik::JointsRequest request;
  request.root_joint = ToSolver(c.root_joint);
  request.elbow_joint = ToSolver(c.elbow_joint);
  request.end_joint = ToSolver(c.end_joint);
  request.target = ToSolver(c.target);
  request.pole = ToSolver(c.pole);
  request.elbow_axis = ToSolver(c.elbow_axis);
  request.twist_angle_rad = c.twist_angle_rad;
  request.weight = c.weight;
  request.soften = c.soften;
  request.tolerance = c.tolerance;
  if (c.elbow_limits) request.elbow_limits = ToSolver(*c.elbow_limits);
  if (c.end_rotation) request.end_rotation = ToSolver(*c.end_rotation);
  request.end_rotation_weight = c.end_rotation_weight;
  const ik::JointsSolution s = ik::SolveTwoBoneJoints(request);
  JointsClaim claim;
  claim.outcome = FromSolver(s.outcome);
  claim.root_correction = FromSolver(s.root_correction);
  claim.elbow_correction = FromSolver(s.elbow_correction);
  claim.end_correction = FromSolver(s.end_correction);
  claim.elbow = FromSolver(s.elbow);
  claim.end = FromSolver(s.end);
  claim.elbow_angle_rad = s.elbow_angle_rad;
  claim.miss_distance = s.miss_distance;
  claim.soften_distance = s.soften_distance;
  claim.root_joint = FromSolver(s.root_joint);
  claim.elbow_joint = FromSolver(s.elbow_joint);
  claim.end_joint = FromSolver(s.end_joint);
  return claim;
}

std::unique_ptr<AnswerSource> InProcessSource() {
  return std::make_unique<InProcess>();
}

}  // namespace ik::verify
