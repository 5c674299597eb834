// ik-verify's text report: the summary tables, the failing cases in full and
// the passing cases that came closest to failing.
#include "verify_suite/text_report.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "nlohmann/json.hpp"
#include "verify/text.h"
#include "verify_suite/json_report.h"
#include "verify_suite/report_format.h"
#include "verify_suite/summary.h"

namespace ik::verify {
namespace {

using nlohmann::json;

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
  const json c = CaseLineJson(r);
  out << "    case: " << c.dump(-1, ' ', false, json::error_handler_t::replace)
      << "\n";
}

void WriteCaseKindTable(std::ostream& out,
                        const std::vector<CaseResult>& results) {
  out << "\n"
      << Pad("feature", 20, false) << Pad("cases", 8) << Pad("pass", 8)
      << Pad("fail", 6) << Pad("answers", 10) << Pad("skipped paths", 15)
      << Pad("limited", 9) << "\n";
  const std::vector<CaseKindSummary> rows = SummarizeCaseKinds(results);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const CaseKindSummary& s = rows[k];
    const bool total = k == rows.size() - 1;
    if (total) out << std::string(76, '-') << "\n";
    out << Pad(total ? "total" : std::string(CaseKindName(s.kind)), 20, false)
        << Pad(std::to_string(s.cases), 8) << Pad(std::to_string(s.passed), 8)
        << Pad(std::to_string(s.failed), 6)
        << Pad(std::to_string(s.answers), 10)
        << Pad(std::to_string(s.skipped_paths), 15)
        << Pad(std::to_string(s.expected_limited), 9) << "\n";
  }
  out << "(answers: paths answered and verified; skipped: SolveBatch cannot "
         "carry limits, stretch, soften or a reference direction other than "
         "+x, Solve3Batch (no bend_normal) is not a path, and a server that "
         "answers SolveJoints UNIMPLEMENTED skips its joint paths; limited: "
         "cases expected LIMITED)\n";
  const std::vector<std::size_t> failed = FailedCheckCounts(results);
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
  WriteCaseKindTable(out, results);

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

}  // namespace ik::verify
