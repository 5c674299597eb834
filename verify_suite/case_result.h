// One case of an ik-verify run and what became of it: the answers each path
// (RPC or in-process call) gave, their verdicts and the paths' agreement.
#ifndef IK_VERIFY_SUITE_CASE_RESULT_H_
#define IK_VERIFY_SUITE_CASE_RESULT_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "verify/geometry.h"
#include "verify/report.h"
#include "verify/types.h"
#include "verify_suite/named_case.h"

namespace ik::verify {

// The path an answer came by: the API's RPCs, or in process the library's
// SolveTwoBone (kSolve), SolveTwoBoneBatch (kBatch), SolveTwoBone3 (kSolve3)
// and SolveTwoBoneJoints (kSolveJoints). Solve3Batch is not a path: its
// answer carries no bend_normal.
enum class Path {
  kSolve,
  kBatch,
  kStream,
  kSolve3,
  kStream3,
  kSolveJoints,
  kJointsBatch,
};
// "Solve", "SolveBatch", "SolveStream", "Solve3", "Solve3Stream",
// "SolveJoints", "SolveJointsBatch".
std::string_view PathName(Path path);

// What a case exercises: planar or 3D, and which reach shaping (the reports'
// "feature" table and field).
enum class CaseKind {
  kPlanar,     // 2D, no limits, stretch or soften
  kLimits,     // 2D with joint limits
  kStretch,    // 2D with stretch enabled
  kSoften,     // 2D with soften > 0
  k3d,         // 3D (Solve3), no stretch or soften
  k3dStretch,  // 3D with stretch enabled
  k3dSoften,   // 3D with soften > 0
  k3dLimits,   // 3D with elbow_limits
  kJoints,     // joint frames (SolveJoints)
};
inline constexpr int kNumCaseKinds = 9;
static_assert(static_cast<int>(CaseKind::kJoints) + 1 == kNumCaseKinds,
              "kNumCaseKinds counts the enumerators of CaseKind");
// "planar", "limits", "stretch", "soften", "3d", "3d_stretch", "3d_soften",
// "3d_limits", "joints".
std::string_view CaseKindName(CaseKind kind);

struct PathResult {
  Path path = Path::kSolve;
  // False when the path gave no answer: `error` says why (an RPC status).
  bool answered = false;
  std::string error;
  Claim claim;               // planar cases
  Claim3 claim_3d;           // spatial cases (CaseResult::case_3d set)
  JointsClaim claim_joints;  // joint-frame cases (case_joints set)
  Report report;             // valid when answered
};

struct CaseResult {
  // For a spatial case: its name, and as `c` the planar stand-in the reports
  // draw and classify (root at the origin, target at (d, 0), same lengths,
  // tolerance, stretch and soften).
  NamedCase named;
  // The Solve3 case, for a spatial case.
  std::optional<Case3> case_3d;
  // The SolveJoints case, for a joint-frame case (named.c is then the
  // planar stand-in of its bones in root coordinates).
  std::optional<JointsCase> case_joints;
  std::vector<PathResult> paths;
  // Paths that could not carry the case and were not asked (SolveBatch for a
  // reference direction other than +x or with limits/stretch/soften), or
  // that the server does not implement (SolveJoints, SolveJointsBatch
  // answered UNIMPLEMENTED).
  std::vector<Path> skipped;
  // Disagreements between paths ("SolveBatch vs Solve: ...").
  std::vector<std::string> disagreements;

  // Every path answered, every answer passed, all agree. A case whose every
  // path was skipped (a server without SolveJoints) passes: nothing was
  // claimed; the reports count its skipped paths.
  bool passed() const;
  // Neither spatial nor joint-frame.
  bool planar() const { return !case_3d && !case_joints; }
  // The edge class and expected outcome (from the first answered path).
  EdgeClass edge_class() const;
  // Worst relative position error and miss gap over the paths; summed
  // minimisation time.
  double relative_position_error() const;
  double relative_miss_gap() const;
  double ceres_seconds() const;
  CaseKind kind() const;
};

// A spatial case as a result to answer (named = its planar stand-in).
CaseResult CaseResultFor3(NamedCase3 named);
// A joint-frame case as a result to answer (named = its bones' planar
// stand-in: the root at the origin, the target at (d, 0), lengths and d in
// the root joint's coordinates).
CaseResult CaseResultForJoints(NamedJointsCase named);

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_CASE_RESULT_H_
