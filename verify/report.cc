// Check names and the text forms of a Report.
#include "verify/report.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "verify/text.h"

namespace ik::verify {

using text::Num;

std::string_view CheckName(Check check) {
  switch (check) {
    case Check::kCaseValid:
      return "case_valid";
    case Check::kFinite:
      return "finite";
    case Check::kAngleRange:
      return "angle_range";
    case Check::kForwardKinematics:
      return "forward_kinematics";
    case Check::kMissDistance:
      return "miss_distance";
    case Check::kOptimality:
      return "optimality";
    case Check::kOutcome:
      return "outcome";
    case Check::kReachedMiss:
      return "reached_miss";
    case Check::kBend:
      return "bend";
    case Check::kClosestPose:
      return "closest_pose";
    case Check::kOtherPose:
      return "other_pose";
    case Check::kDerivation:
      return "derivation";
    case Check::kLimits:
      return "limits";
    case Check::kStretch:
      return "stretch";
    case Check::kSoften:
      return "soften";
    case Check::kPolePlane:
      return "pole_plane";
    case Check::kBoneLengths:
      return "bone_lengths";
    case Check::kElbowAngle:
      return "elbow_angle";
    case Check::kBendNormal:
      return "bend_normal";
    case Check::kQuaternion:
      return "quaternion";
    case Check::kHingeAxis:
      return "hinge_axis";
    case Check::kFrames:
      return "frames";
    case Check::kWeight:
      return "weight";
    case Check::kEndRotation:
      return "end_rotation";
  }
  return "unknown";
}

bool Report::Failed(Check check) const {
  for (const Failure& f : failures) {
    if (f.check == check) return true;
  }
  return false;
}

std::string Report::BriefReport() const {
  if (passed()) return text::Cat("PASS ", EdgeClassName(edge_class));
  std::vector<std::string> names;
  for (const Failure& f : failures) {
    const std::string name(CheckName(f.check));
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      names.push_back(name);
    }
  }
  return text::Cat("FAIL ", EdgeClassName(edge_class), ": ",
                   text::Join(names, ", "));
}

std::string Report::FullReport() const {
  std::string out = BriefReport();
  for (const Failure& f : failures) {
    out += text::Cat("\n  ", CheckName(f.check), ": ", f.message);
  }
  out += text::Cat(
      "\n  expected ", OutcomeName(expected_outcome), " (",
      decided_by_geometry ? "by the API's table: the optimum is within "
                            "rounding of the tolerance boundary"
                          : "by the numerical optimum",
      "); d=", Num(geometry.distance), " s=", Num(geometry.sum),
      " f=", Num(geometry.difference), " tol=", Num(geometry.tolerance));
  out += text::Cat(
      "\n  optimum: miss=", Num(optimum.miss_distance),
      " shoulder=", Num(optimum.shoulder_angle_rad),
      " elbow=", Num(optimum.elbow_angle_rad), " starts=", optimum.starts,
      " iterations=", optimum.iterations, " termination=", optimum.termination);
  return out;
}

void Fail(Report& report, Check check, std::string message) {
  report.failures.push_back({check, std::move(message)});
}

}  // namespace ik::verify
