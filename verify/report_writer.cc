// Text, JSON and SVG outputs of ik-verify.
#include "verify/report_writer.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <tuple>

#include "nlohmann/json.hpp"
#include "verify/cases.h"
#include "verify/text.h"

namespace ik::verify {
namespace {

using nlohmann::json;

std::string Sci(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2e", v);
  return buffer;
}

std::string Fixed(double v, int decimals) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

std::string Pad(std::string s, std::size_t width, bool right = true) {
  if (s.size() >= width) return s;
  const std::string fill(width - s.size(), ' ');
  return right ? fill + s : s + fill;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

json Finite(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

json Vec3ToJson(const Vec3& v) {
  return {{"x", Finite(v.x)}, {"y", Finite(v.y)}, {"z", Finite(v.z)}};
}

json Claim3ToJson(const Claim3& claim) {
  json out = {{"outcome", OutcomeName(claim.outcome)},
              {"elbow", Vec3ToJson(claim.elbow)},
              {"end", Vec3ToJson(claim.end)},
              {"elbow_angle", Finite(claim.elbow_angle_rad)},
              {"bend_normal", Vec3ToJson(claim.bend_normal)},
              {"miss_distance", Finite(claim.miss_distance)}};
  if (claim.stretch_factor)
    out["stretch_factor"] = Finite(*claim.stretch_factor);
  if (claim.soften_distance) {
    out["soften_distance"] = Finite(*claim.soften_distance);
  }
  return out;
}

json PathToJson(const PathResult& p) {
  json out = {{"rpc", PathName(p.path)}, {"answered", p.answered}};
  if (!p.answered) {
    out["error"] = p.error;
    out["passed"] = false;
    return out;
  }
  const Report& r = p.report;
  out["passed"] = r.passed();
  out["claim"] = p.path == Path::kSolve3 || p.path == Path::kStream3
                     ? Claim3ToJson(p.claim3)
                     : ClaimToJson(p.claim);
  json failures = json::array();
  for (const Failure& f : r.failures) {
    failures.push_back({{"check", CheckName(f.check)}, {"message", f.message}});
  }
  out["failures"] = std::move(failures);
  out["position_error"] = Finite(r.position_error);
  out["relative_position_error"] = Finite(r.relative_position_error);
  out["miss_gap"] = Finite(r.miss_gap);
  out["relative_miss_gap"] = Finite(r.relative_miss_gap);
  const NumericalOptimum& o = r.optimum;
  out["optimum"] = {{"miss_distance", Finite(o.miss_distance)},
                    {"shoulder_angle", Finite(o.shoulder_angle_rad)},
                    {"elbow_angle", Finite(o.elbow_angle_rad)},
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

// The case's fields beyond the case-file ones: its feature, the skipped
// paths, and for a spatial case the Solve3 request.
void AddFeatureFields(const CaseResult& result, json& out) {
  out["feature"] = FeatureName(result.feature());
  if (result.spatial) {
    const Case3& s = *result.spatial;
    out["case3"] = {
        {"root", Vec3ToJson(s.limb.root)}, {"upper", s.limb.upper_length},
        {"lower", s.limb.lower_length},    {"target", Vec3ToJson(s.target)},
        {"pole", Vec3ToJson(s.pole)},      {"tolerance", s.tolerance}};
  }
  json skipped = json::array();
  for (Path p : result.skipped) skipped.push_back(PathName(p));
  out["skipped_paths"] = std::move(skipped);
}

json CaseResultToJson(const CaseResult& result) {
  json out = CaseToJson(result.named);
  AddFeatureFields(result, out);
  out["passed"] = result.passed();
  out["edge_class"] = EdgeClassName(result.edge_class());
  for (const PathResult& p : result.paths) {
    if (p.answered) {
      out["expected"] = OutcomeName(p.report.expected_outcome);
      out["decided_by_geometry"] = p.report.decided_by_geometry;
      const Geometry& g = p.report.geometry;
      out["geometry"] = {{"d", Finite(g.distance)},
                         {"s", Finite(g.sum)},
                         {"f", Finite(g.difference)},
                         {"tol", Finite(g.tolerance)}};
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

// Failing paths of a result, one line each, with every failure's numbers.
void WriteFailureDetail(std::ostream& out, const CaseResult& r) {
  out << "  FAIL " << r.named.name << " [" << EdgeClassName(r.edge_class())
      << "]\n";
  for (const PathResult& p : r.paths) {
    if (!p.answered) {
      out << "    " << PathName(p.path) << ": " << p.error << "\n";
      continue;
    }
    if (p.report.passed()) continue;
    out << "    " << PathName(p.path) << ": " << p.report.BriefReport() << "\n";
    for (const Failure& f : p.report.failures) {
      out << "      " << CheckName(f.check) << ": " << f.message << "\n";
    }
  }
  for (const std::string& d : r.disagreements) {
    out << "    agreement: " << d << "\n";
  }
  json c = CaseToJson(r.named);
  AddFeatureFields(r, c);
  out << "    case: " << c.dump(-1, ' ', false, json::error_handler_t::replace)
      << "\n";
}

// --- SVG ---------------------------------------------------------------------

std::string Escape(std::string_view s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        // Control characters are not allowed in XML 1.0.
        if (static_cast<unsigned char>(ch) >= 0x20) out += ch;
    }
  }
  return out;
}

const char* ClassColour(EdgeClass c) {
  switch (c) {
    case EdgeClass::kReached:
      return "#1f77b4";
    case EdgeClass::kSingularStretched:
      return "#2ca02c";
    case EdgeClass::kSingularFolded:
      return "#17becf";
    case EdgeClass::kTooFar:
      return "#ff7f0e";
    case EdgeClass::kTooClose:
      return "#9467bd";
    case EdgeClass::kTargetAtRoot:
      return "#8c564b";
  }
  return "#000000";
}

using LimbKey =
    std::tuple<std::uint64_t, std::uint64_t, std::uint64_t, std::uint64_t>;
LimbKey KeyOf(const Limb& limb) {
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  return {bits(limb.root.x), bits(limb.root.y), bits(limb.upper_length),
          bits(limb.lower_length)};
}

std::string F(double v) { return Fixed(v, 2); }

// Four significant digits, for titles.
std::string Short(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

constexpr double kPanel = 330.0;       // px, square
constexpr double kPlotRadius = 135.0;  // px from the panel centre
constexpr double kViewRadius = 1.4;    // in total lengths
constexpr int kColumns = 4;
constexpr std::size_t kMaxPanels = 12;
constexpr std::size_t kMaxLabels = 25;

// One panel: the limb (or, for the shared panel, nothing: units of s).
void WritePanel(std::ostream& svg, double x0, double y0,
                const std::string& title, const Limb* limb,
                const std::vector<CaseResult>& results,
                const std::vector<std::size_t>& members,
                std::size_t max_points) {
  const double cx = x0 + kPanel / 2;
  const double cy = y0 + kPanel / 2 + 10;
  svg << "<g class=\"panel\">\n";
  svg << "<rect x=\"" << F(x0 + 2) << "\" y=\"" << F(y0 + 2) << "\" width=\""
      << F(kPanel - 4) << "\" height=\"" << F(kPanel - 4)
      << "\" fill=\"#ffffff\" stroke=\"#cccccc\"/>\n";
  svg << "<text x=\"" << F(x0 + 8) << "\" y=\"" << F(y0 + 18)
      << "\" font-size=\"11\">" << Escape(title) << "</text>\n";
  const double outer = kPlotRadius / kViewRadius;  // px per total length
  double inner = 0.0;
  if (limb != nullptr) {
    const double s = limb->upper_length + limb->lower_length;
    inner = outer * std::abs(limb->upper_length - limb->lower_length) / s;
  }
  // The annulus: reachable targets.
  svg << "<path class=\"annulus\" fill=\"#e8f0fa\" fill-rule=\"evenodd\" "
         "stroke=\"#6b8fb5\" d=\"M "
      << F(cx + outer) << " " << F(cy) << " A " << F(outer) << " " << F(outer)
      << " 0 1 0 " << F(cx - outer) << " " << F(cy) << " A " << F(outer) << " "
      << F(outer) << " 0 1 0 " << F(cx + outer) << " " << F(cy);
  if (inner > 0.5) {
    svg << " M " << F(cx + inner) << " " << F(cy) << " A " << F(inner) << " "
        << F(inner) << " 0 1 0 " << F(cx - inner) << " " << F(cy) << " A "
        << F(inner) << " " << F(inner) << " 0 1 0 " << F(cx + inner) << " "
        << F(cy);
  }
  svg << " Z\"/>\n";
  svg << "<circle class=\"view\" cx=\"" << F(cx) << "\" cy=\"" << F(cy)
      << "\" r=\"" << F(kPlotRadius) << "\" fill=\"none\" stroke=\"#dddddd\" "
      << "stroke-dasharray=\"3 3\"/>\n";
  // The root.
  svg << "<path class=\"root\" d=\"M " << F(cx - 5) << " " << F(cy) << " L "
      << F(cx + 5) << " " << F(cy) << " M " << F(cx) << " " << F(cy - 5)
      << " L " << F(cx) << " " << F(cy + 5)
      << "\" stroke=\"#000000\" stroke-width=\"1.5\"/>\n";

  std::size_t passing = 0;
  for (std::size_t i : members) passing += results[i].passed() ? 1 : 0;
  const std::size_t stride =
      passing > max_points ? (passing + max_points - 1) / max_points : 1;
  std::size_t seen = 0;
  std::size_t labels = 0;
  for (std::size_t i : members) {
    const CaseResult& r = results[i];
    const bool failed = !r.passed();
    if (!failed && (seen++ % stride) != 0) continue;
    const Case& c = r.named.c;
    const double s = c.limb.upper_length + c.limb.lower_length;
    double ux = (c.target.x - c.limb.root.x) / s;
    double uy = (c.target.y - c.limb.root.y) / s;
    const double radius = std::hypot(ux, uy);
    const bool pinned = !(radius <= kViewRadius);
    if (pinned) {
      const double angle = std::atan2(uy, ux);
      ux = kViewRadius * std::cos(angle);
      uy = kViewRadius * std::sin(angle);
    }
    const double px = cx + ux * outer;
    const double py = cy - uy * outer;  // SVG's y runs down
    const char* colour = ClassColour(r.edge_class());
    svg << "<circle class=\"target " << EdgeClassName(r.edge_class())
        << "\" cx=\"" << F(px) << "\" cy=\"" << F(py) << "\" r=\"2.5\" ";
    if (pinned) {
      svg << "fill=\"none\" stroke=\"" << colour << "\"";
    } else {
      svg << "fill=\"" << colour << "\"";
    }
    svg << "><title>" << Escape(r.named.name) << "</title></circle>\n";
    if (failed) {
      svg << "<path class=\"failure\" d=\"M " << F(px - 5) << " " << F(py - 5)
          << " L " << F(px + 5) << " " << F(py + 5) << " M " << F(px - 5) << " "
          << F(py + 5) << " L " << F(px + 5) << " " << F(py - 5)
          << "\" stroke=\"#d62728\" stroke-width=\"2\"><title>"
          << Escape(r.named.name) << "</title></path>\n";
      if (labels++ < kMaxLabels) {
        svg << "<text class=\"label\" x=\"" << F(px + 6) << "\" y=\""
            << F(py - 6) << "\" font-size=\"9\" fill=\"#d62728\">"
            << Escape(r.named.name) << "</text>\n";
      }
    }
  }
  svg << "</g>\n";
}

}  // namespace

std::vector<ClassSummary> Summarize(const std::vector<CaseResult>& results) {
  std::vector<ClassSummary> rows(kNumEdgeClasses + 1);
  std::vector<std::vector<double>> times(kNumEdgeClasses + 1);
  for (int k = 0; k < kNumEdgeClasses; ++k) {
    rows[k].edge_class = static_cast<EdgeClass>(k);
  }
  for (const CaseResult& r : results) {
    const int k = static_cast<int>(r.edge_class());
    for (int row : {k, kNumEdgeClasses}) {
      ClassSummary& s = rows[row];
      ++s.cases;
      (r.passed() ? s.passed : s.failed) += 1;
      s.worst_position_error =
          std::max(s.worst_position_error, r.relative_position_error());
      s.worst_miss_gap = std::max(s.worst_miss_gap, r.relative_miss_gap());
      times[row].push_back(r.ceres_seconds());
    }
  }
  for (std::size_t row = 0; row < rows.size(); ++row) {
    rows[row].median_ceres_seconds = Median(times[row]);
  }
  return rows;
}

std::vector<FeatureSummary> SummarizeFeatures(
    const std::vector<CaseResult>& results) {
  std::vector<FeatureSummary> rows(kNumFeatures + 1);
  for (int k = 0; k < kNumFeatures; ++k) {
    rows[k].feature = static_cast<Feature>(k);
  }
  for (const CaseResult& r : results) {
    const int k = static_cast<int>(r.feature());
    bool limited = false;
    std::size_t answers = 0;
    for (const PathResult& p : r.paths) {
      if (!p.answered) continue;
      ++answers;
      limited = limited || p.report.expected_outcome == Outcome::kLimited;
    }
    for (int row : {k, kNumFeatures}) {
      FeatureSummary& s = rows[row];
      ++s.cases;
      (r.passed() ? s.passed : s.failed) += 1;
      s.answers += answers;
      s.skipped_paths += r.skipped.size();
      s.expected_limited += limited ? 1 : 0;
    }
  }
  return rows;
}

namespace {

// Failed paths per check, over the run.
std::vector<std::size_t> FailedChecks(const std::vector<CaseResult>& results) {
  std::vector<std::size_t> counts(kNumChecks, 0);
  for (const CaseResult& r : results) {
    for (const PathResult& p : r.paths) {
      if (!p.answered) continue;
      for (int k = 0; k < kNumChecks; ++k) {
        if (p.report.Failed(static_cast<Check>(k))) ++counts[k];
      }
    }
  }
  return counts;
}

void WriteFeatureTable(std::ostream& out,
                       const std::vector<CaseResult>& results) {
  out << "\n"
      << Pad("feature", 20, false) << Pad("cases", 8) << Pad("pass", 8)
      << Pad("fail", 6) << Pad("answers", 10) << Pad("skipped paths", 15)
      << Pad("limited", 9) << "\n";
  const std::vector<FeatureSummary> rows = SummarizeFeatures(results);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const FeatureSummary& s = rows[k];
    const bool total = k == rows.size() - 1;
    if (total) out << std::string(76, '-') << "\n";
    out << Pad(total ? "total" : std::string(FeatureName(s.feature)), 20, false)
        << Pad(std::to_string(s.cases), 8) << Pad(std::to_string(s.passed), 8)
        << Pad(std::to_string(s.failed), 6)
        << Pad(std::to_string(s.answers), 10)
        << Pad(std::to_string(s.skipped_paths), 15)
        << Pad(std::to_string(s.expected_limited), 9) << "\n";
  }
  out << "(answers: paths answered and verified; skipped: SolveBatch cannot "
         "carry limits, stretch, soften or a reference direction other than "
         "+x, and Solve3Batch (no bend_normal) is not a path; limited: cases "
         "expected LIMITED)\n";
  const std::vector<std::size_t> failed = FailedChecks(results);
  std::vector<std::string> parts;
  for (int k = 0; k < kNumChecks; ++k) {
    if (failed[k] > 0) {
      parts.push_back(
          text::Cat(CheckName(static_cast<Check>(k)), " ", failed[k]));
    }
  }
  if (!parts.empty()) {
    out << "failed checks (answers): " << text::Join(parts, ", ") << "\n";
  }
}

}  // namespace

void WriteText(std::ostream& out, const RunInfo& info,
               const std::vector<CaseResult>& results, std::size_t worst) {
  std::vector<std::string> parts;
  if (info.catalogue_cases > 0) {
    parts.push_back(text::Cat(info.catalogue_cases, " catalogue"));
  }
  if (info.random_cases > 0) {
    parts.push_back(
        text::Cat(info.random_cases, " random (seed ", info.seed, ")"));
  }
  if (info.file_cases > 0) {
    parts.push_back(text::Cat(info.file_cases, " from file"));
  }
  out << "ik-verify: " << results.size() << " cases ("
      << text::Join(parts, ", ") << ") against " << info.source << ", engine "
      << info.engine << "\n";
  out << "answers " << Fixed(info.answer_seconds, 2) << " s, verification "
      << Fixed(info.verify_seconds, 2) << " s";
  if (!results.empty()) {
    out << " (" << Fixed(info.verify_seconds / results.size() * 1e6, 1)
        << " us per case wall";
    if (info.verify_threads > 1) {
      out << " on " << info.verify_threads << " threads";
    }
    out << ")";
  }
  out << "\n\n";
  out << Pad("outcome class", 20, false) << Pad("cases", 8) << Pad("pass", 8)
      << Pad("fail", 6) << Pad("worst pos err", 15) << Pad("worst miss gap", 16)
      << Pad("median ceres", 14) << "\n";
  const std::vector<ClassSummary> rows = Summarize(results);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const ClassSummary& s = rows[k];
    const bool total = k == rows.size() - 1;
    if (total) out << std::string(87, '-') << "\n";
    out << Pad(total ? "total" : std::string(EdgeClassName(s.edge_class)), 20,
               false)
        << Pad(std::to_string(s.cases), 8) << Pad(std::to_string(s.passed), 8)
        << Pad(std::to_string(s.failed), 6)
        << Pad(s.cases ? Sci(s.worst_position_error) : "-", 15)
        << Pad(s.cases ? Sci(s.worst_miss_gap) : "-", 16)
        << Pad(s.cases ? Fixed(s.median_ceres_seconds * 1e6, 1) + " us" : "-",
               14)
        << "\n";
  }
  out << "(errors relative: positions to |root|_1 + upper + lower, miss gaps "
         "(claimed - numerical optimum) to upper + lower; 3D cases are "
         "classified in their bend plane)\n";
  WriteFeatureTable(out, results);

  std::vector<std::size_t> failing;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (!results[i].passed()) failing.push_back(i);
  }
  if (!failing.empty()) {
    out << "\n"
        << failing.size() << " failing case" << (failing.size() == 1 ? "" : "s")
        << ":\n";
    for (std::size_t k = 0; k < failing.size() && k < worst; ++k) {
      WriteFailureDetail(out, results[failing[k]]);
    }
    if (failing.size() > worst) {
      out << "  ... and " << failing.size() - worst << " more:";
      for (std::size_t k = worst; k < failing.size() && k < worst + 100; ++k) {
        out << " " << results[failing[k]].named.name;
      }
      if (failing.size() > worst + 100) out << " ...";
      out << "\n";
    }
  }
  // The passing cases that came closest to failing.
  std::vector<std::size_t> order(results.size());
  std::iota(order.begin(), order.end(), 0);
  const std::size_t shown = std::min<std::size_t>(worst, 5);
  for (int pass = 0; pass < 2; ++pass) {
    const auto key = [&](std::size_t i) {
      return pass == 0 ? results[i].relative_position_error()
                       : results[i].relative_miss_gap();
    };
    std::partial_sort(
        order.begin(), order.begin() + std::min(shown, order.size()),
        order.end(),
        [&](std::size_t a, std::size_t b) { return key(a) > key(b); });
    out << "\n"
        << (pass == 0 ? "largest position errors" : "largest miss gaps")
        << ":\n";
    for (std::size_t k = 0; k < shown && k < order.size(); ++k) {
      const CaseResult& r = results[order[k]];
      out << "  " << Pad(Sci(key(order[k])), 10) << "  " << r.named.name << " ["
          << EdgeClassName(r.edge_class()) << "]"
          << (r.passed() ? "" : " FAIL");
      for (const PathResult& p : r.paths) {
        if (!p.answered) continue;
        out << "  " << PathName(p.path) << " "
            << (pass == 0 ? p.report.position_error : p.report.miss_gap);
      }
      out << " (absolute)\n";
    }
  }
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
  for (const FeatureSummary& s : SummarizeFeatures(results)) {
    features.push_back({{"feature", FeatureName(s.feature)},
                        {"cases", s.cases},
                        {"passed", s.passed},
                        {"failed", s.failed},
                        {"answers", s.answers},
                        {"skipped_paths", s.skipped_paths},
                        {"expected_limited", s.expected_limited}});
  }
  features.back()["feature"] = "total";
  json checks = json::object();
  const std::vector<std::size_t> failed_checks = FailedChecks(results);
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

absl::Status WriteSvg(const std::string& path, const RunInfo& info,
                      const std::vector<CaseResult>& results,
                      std::size_t max_points_per_panel) {
  // Panels: the most used limbs, the rest together.
  std::map<LimbKey, std::vector<std::size_t>> by_limb;
  for (std::size_t i = 0; i < results.size(); ++i) {
    by_limb[KeyOf(results[i].named.c.limb)].push_back(i);
  }
  std::vector<const std::vector<std::size_t>*> groups;
  for (const auto& [key, members] : by_limb) groups.push_back(&members);
  std::stable_sort(groups.begin(), groups.end(),
                   [](auto* a, auto* b) { return a->size() > b->size(); });
  std::vector<std::size_t> others;
  if (groups.size() > kMaxPanels) {
    for (std::size_t g = kMaxPanels - 1; g < groups.size(); ++g) {
      others.insert(others.end(), groups[g]->begin(), groups[g]->end());
    }
    std::sort(others.begin(), others.end());
    groups.resize(kMaxPanels - 1);
  }
  const std::size_t panels = groups.size() + (others.empty() ? 0 : 1);
  const int columns = static_cast<int>(
      std::min<std::size_t>(kColumns, std::max<std::size_t>(panels, 1)));
  const int rows = static_cast<int>((panels + columns - 1) / columns);
  const double legend = 56.0;
  const double width = columns * kPanel;
  const double height = legend + std::max(rows, 1) * kPanel;

  std::ofstream svg(path, std::ios::binary | std::ios::trunc);
  if (!svg) return absl::InternalError("cannot write " + path);
  std::size_t failed = 0;
  for (const CaseResult& r : results) failed += r.passed() ? 0 : 1;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << F(width)
      << "\" height=\"" << F(height) << "\" viewBox=\"0 0 " << F(width) << " "
      << F(height) << "\" font-family=\"sans-serif\">\n";
  svg << "<title>ik-verify: " << results.size() << " cases, " << failed
      << " failed, against " << Escape(info.source) << "</title>\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"#fafafa\"/>\n";
  svg << "<g class=\"legend\">\n<text x=\"8\" y=\"18\" font-size=\"13\">"
      << "ik-verify: " << results.size() << " cases, " << failed
      << " failed, against " << Escape(info.source)
      << " (shaded: the reachable annulus; dashed: the view, " << kViewRadius
      << " total lengths)</text>\n";
  double lx = 8;
  for (int k = 0; k < kNumEdgeClasses; ++k) {
    const auto c = static_cast<EdgeClass>(k);
    svg << "<circle cx=\"" << F(lx + 4) << "\" cy=\"38\" r=\"4\" fill=\""
        << ClassColour(c) << "\"/><text x=\"" << F(lx + 12)
        << "\" y=\"42\" font-size=\"11\">" << EdgeClassName(c) << "</text>\n";
    lx += 20 + 7.0 * EdgeClassName(c).size();
  }
  svg << "<path d=\"M " << F(lx) << " 34 L " << F(lx + 8) << " 42 M " << F(lx)
      << " 42 L " << F(lx + 8)
      << " 34\" stroke=\"#d62728\" stroke-width=\"2\"/><text x=\"" << F(lx + 12)
      << "\" y=\"42\" font-size=\"11\">failure</text>\n";
  lx += 70;
  svg << "<circle cx=\"" << F(lx + 4)
      << "\" cy=\"38\" r=\"4\" fill=\"none\" stroke=\"#555555\"/><text x=\""
      << F(lx + 12) << "\" y=\"42\" font-size=\"11\">beyond the view, on its "
      << "ray</text>\n";
  // What the cases exercise; 3D cases are drawn in their bend plane (root at
  // the panel's centre, target on +x).
  std::vector<FeatureSummary> feature_rows = SummarizeFeatures(results);
  feature_rows.pop_back();  // the total row
  std::vector<std::string> features;
  for (const FeatureSummary& s : feature_rows) {
    if (s.cases == 0) continue;
    features.push_back(text::Cat(FeatureName(s.feature), " ", s.cases, " (",
                                 s.failed, " failed)"));
  }
  svg << "<text class=\"features\" x=\"8\" y=\"54\" font-size=\"10\">"
      << Escape(text::Cat("features: ", text::Join(features, ", "),
                          "; 3D targets drawn in their bend plane"))
      << "</text>\n</g>\n";

  std::size_t panel = 0;
  const auto origin = [&](std::size_t p) {
    return std::pair<double, double>{(p % columns) * kPanel,
                                     legend + (p / columns) * kPanel};
  };
  for (const std::vector<std::size_t>* members : groups) {
    const Limb& limb = results[members->front()].named.c.limb;
    const auto [x0, y0] = origin(panel++);
    const std::string title =
        text::Cat("upper ", Short(limb.upper_length), ", lower ",
                  Short(limb.lower_length), ", root (", Short(limb.root.x),
                  ", ", Short(limb.root.y), "): ", members->size(), " cases");
    WritePanel(svg, x0, y0, title, &limb, results, *members,
               max_points_per_panel);
  }
  if (!others.empty()) {
    const auto [x0, y0] = origin(panel++);
    WritePanel(
        svg, x0, y0,
        text::Cat(by_limb.size() - groups.size(),
                  " other limbs, in total lengths: ", others.size(), " cases"),
        nullptr, results, others, max_points_per_panel);
  }
  svg << "</svg>\n";
  svg.close();
  if (!svg) return absl::InternalError("error writing " + path);
  return absl::OkStatus();
}

}  // namespace ik::verify
