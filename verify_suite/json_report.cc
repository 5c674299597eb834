// ik-verify's JSON report: every case with every path's claim and verdict.
#include "verify_suite/json_report.h"

#include <fstream>
#include <string>
#include <utility>

#include "nlohmann/json.hpp"
#include "verify_suite/case_files.h"
#include "verify_suite/summary.h"

namespace ik::verify {
namespace {

using nlohmann::json;

json PathToJson(const PathResult& p) {
  json out = {{"rpc", PathName(p.path)}, {"answered", p.answered}};
  if (!p.answered) {
    out["error"] = p.error;
    out["passed"] = false;
    return out;
  }
  const Report& r = p.report;
  out["passed"] = r.passed();
  if (p.path == Path::kSolveJoints || p.path == Path::kJointsBatch) {
    out["claim"] = JointsClaimToJson(p.claim_joints);
  } else if (p.path == Path::kSolve3 || p.path == Path::kStream3) {
    out["claim"] = Claim3ToJson(p.claim_3d);
  } else {
    out["claim"] = ClaimToJson(p.claim);
  }
  json failures = json::array();
  for (const Failure& f : r.failures) {
    failures.push_back({{"check", CheckName(f.check)}, {"message", f.message}});
  }
  out["failures"] = std::move(failures);
  out["position_error"] = JsonNumber(r.position_error);
  out["relative_position_error"] = JsonNumber(r.relative_position_error);
  out["miss_gap"] = JsonNumber(r.miss_gap);
  out["relative_miss_gap"] = JsonNumber(r.relative_miss_gap);
  const NumericalOptimum& o = r.optimum;
  out["optimum"] = {{"miss_distance", JsonNumber(o.miss_distance)},
                    {"shoulder_angle", JsonNumber(o.shoulder_angle_rad)},
                    {"elbow_angle", JsonNumber(o.elbow_angle_rad)},
                    {"iterations", o.iterations},
                    {"total_iterations", o.total_iterations},
                    {"starts", o.starts},
                    {"best_from_claim", o.best_from_claim},
                    {"polished", o.polished},
                    {"early_exit", o.early_exit},
                    {"termination", o.termination},
                    {"seconds", o.seconds}};
  return out;
}

json CaseResultToJson(const CaseResult& result) {
  json out = CaseLineJson(result);
  out["passed"] = result.passed();
  out["edge_class"] = EdgeClassName(result.edge_class());
  for (const PathResult& p : result.paths) {
    if (p.answered) {
      out["expected"] = OutcomeName(p.report.expected_outcome);
      out["decided_by_geometry"] = p.report.decided_by_geometry;
      const Geometry& g = p.report.geometry;
      out["geometry"] = {{"d", JsonNumber(g.distance)},
                         {"s", JsonNumber(g.sum)},
                         {"f", JsonNumber(g.difference)},
                         {"tol", JsonNumber(g.tolerance)}};
      break;
    }
  }
  json paths = json::array();
  for (const PathResult& p : result.paths) paths.push_back(PathToJson(p));
  out["paths"] = std::move(paths);
  out["disagreements"] = result.disagreements;
  return out;
}

json InfoToJson(const RunInfo& info) {
  return {{"source", info.source},
          {"engine", info.engine},
          {"catalogue_cases", info.catalogue_cases},
          {"random_cases", info.random_cases},
          {"seed", info.seed},
          {"file_cases", info.file_cases},
          {"answer_seconds", info.answer_seconds},
          {"verify_seconds", info.verify_seconds},
          {"verify_threads", info.verify_threads}};
}

}  // namespace

json CaseLineJson(const CaseResult& result) {
  json out = CaseToJson(result.named);
  out["feature"] = CaseKindName(result.kind());
  if (result.case_3d) {
    out["case3"] = Case3ToJson(*result.case_3d);
  }
  if (result.case_joints) {
    out["joints_case"] = JointsCaseToJson(*result.case_joints);
  }
  json skipped = json::array();
  for (Path p : result.skipped) skipped.push_back(PathName(p));
  out["skipped_paths"] = std::move(skipped);
  return out;
}

absl::Status WriteJson(const std::string& path, const RunInfo& info,
                       const std::vector<CaseResult>& results) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::InternalError("cannot write " + path);
  json summary = json::array();
  for (const ClassSummary& s : Summarize(results)) {
    summary.push_back(
        {{"edge_class", EdgeClassName(s.edge_class)},
         {"cases", s.cases},
         {"passed", s.passed},
         {"failed", s.failed},
         {"worst_relative_position_error", s.worst_position_error},
         {"worst_relative_miss_gap", s.worst_miss_gap},
         {"median_ceres_seconds", s.median_ceres_seconds}});
  }
  summary.back()["edge_class"] = "total";
  json features = json::array();
  for (const CaseKindSummary& s : SummarizeCaseKinds(results)) {
    features.push_back({{"feature", CaseKindName(s.kind)},
                        {"cases", s.cases},
                        {"passed", s.passed},
                        {"failed", s.failed},
                        {"answers", s.answers},
                        {"skipped_paths", s.skipped_paths},
                        {"expected_limited", s.expected_limited}});
  }
  features.back()["feature"] = "total";
  json checks = json::object();
  const std::vector<std::size_t> failed_checks = FailedCheckCounts(results);
  for (int k = 0; k < kNumChecks; ++k) {
    checks[std::string(CheckName(static_cast<Check>(k)))] = failed_checks[k];
  }
  std::size_t failed = 0;
  for (const CaseResult& r : results) failed += r.passed() ? 0 : 1;
  const auto dump = [](const json& j) {
    return j.dump(-1, ' ', false, json::error_handler_t::replace);
  };
  out << "{\"tool\":\"ik-verify\",\"run\":" << dump(InfoToJson(info))
      << ",\"cases_total\":" << results.size() << ",\"cases_failed\":" << failed
      << ",\"summary\":" << dump(summary)
      << ",\"feature_summary\":" << dump(features)
      << ",\"failed_checks\":" << dump(checks) << ",\"cases\":[";
  for (std::size_t i = 0; i < results.size(); ++i) {
    out << (i ? ",\n" : "\n") << dump(CaseResultToJson(results[i]));
  }
  out << "\n]}\n";
  out.close();
  if (!out) return absl::InternalError("error writing " + path);
  return absl::OkStatus();
}

}  // namespace ik::verify
