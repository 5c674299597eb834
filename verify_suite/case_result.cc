// Paths, case kinds and the per-case roll-ups of a run.
#include "verify_suite/case_result.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "verify/joints_verifier.h"

namespace ik::verify {

std::string_view CaseKindName(CaseKind kind) {
  switch (kind) {
    case CaseKind::kPlanar:
      return "planar";
    case CaseKind::kLimits:
      return "limits";
    case CaseKind::kStretch:
      return "stretch";
    case CaseKind::kSoften:
      return "soften";
    case CaseKind::k3d:
      return "3d";
    case CaseKind::k3dStretch:
      return "3d_stretch";
    case CaseKind::k3dSoften:
      return "3d_soften";
    case CaseKind::k3dLimits:
      return "3d_limits";
    case CaseKind::kJoints:
      return "joints";
  }
  return "unknown";
}

CaseKind CaseResult::kind() const {
  if (case_joints) return CaseKind::kJoints;
  if (case_3d) {
    if (case_3d->stretch.enabled) return CaseKind::k3dStretch;
    if (case_3d->soften != 0.0) return CaseKind::k3dSoften;
    if (case_3d->elbow_limits) return CaseKind::k3dLimits;
    return CaseKind::k3d;
  }
  if (named.c.limits) return CaseKind::kLimits;
  if (named.c.stretch.enabled) return CaseKind::kStretch;
  if (named.c.soften != 0.0) return CaseKind::kSoften;
  return CaseKind::kPlanar;
}

CaseResult CaseResultFor3(NamedCase3 named) {
  CaseResult result;
  const Case3& c = named.c;
  const Vec3& root = c.limb.root;
  Case planar;
  planar.limb = {{0.0, 0.0}, c.limb.upper_length, c.limb.lower_length};
  planar.target = {
      std::hypot(c.target.x - root.x, c.target.y - root.y, c.target.z - root.z),
      0.0};
  planar.bend = Bend::kNegative;
  planar.tolerance = c.tolerance;
  planar.stretch = c.stretch;
  planar.soften = c.soften;
  result.named = {std::move(named.name), planar};
  result.case_3d = c;
  return result;
}

CaseResult CaseResultForJoints(NamedJointsCase named) {
  CaseResult result;
  const JointsCase& c = named.c;
  const JointsChainLengths lengths = MeasureJointsChain(c);
  Case planar;
  planar.limb = {{0.0, 0.0}, lengths.upper, lengths.lower};
  planar.target = {lengths.target_distance, 0.0};
  planar.tolerance = c.tolerance;
  planar.soften = c.soften;
  result.named = {std::move(named.name), planar};
  result.case_joints = c;
  return result;
}

std::string_view PathName(Path path) {
  switch (path) {
    case Path::kSolve:
      return "Solve";
    case Path::kBatch:
      return "SolveBatch";
    case Path::kStream:
      return "SolveStream";
    case Path::kSolve3:
      return "Solve3";
    case Path::kStream3:
      return "Solve3Stream";
    case Path::kSolveJoints:
      return "SolveJoints";
    case Path::kJointsBatch:
      return "SolveJointsBatch";
  }
  return "unknown";
}

bool CaseResult::passed() const {
  if (paths.empty()) return !skipped.empty() && disagreements.empty();
  if (!disagreements.empty()) return false;
  for (const PathResult& p : paths) {
    if (!p.answered || !p.report.passed()) return false;
  }
  return true;
}

EdgeClass CaseResult::edge_class() const {
  for (const PathResult& p : paths) {
    if (p.answered) return p.report.edge_class;
  }
  return ClassifyGeometry(MeasureGeometry(named.c));
}

double CaseResult::relative_position_error() const {
  double worst = 0.0;
  for (const PathResult& p : paths) {
    if (p.answered) worst = std::max(worst, p.report.relative_position_error);
  }
  return worst;
}

double CaseResult::relative_miss_gap() const {
  double worst = -std::numeric_limits<double>::infinity();
  for (const PathResult& p : paths) {
    if (p.answered) worst = std::max(worst, p.report.relative_miss_gap);
  }
  return std::isfinite(worst) ? worst : 0.0;
}

double CaseResult::ceres_seconds() const {
  double total = 0.0;
  for (const PathResult& p : paths) {
    if (p.answered) total += p.report.optimum.seconds;
  }
  return total;
}

}  // namespace ik::verify
