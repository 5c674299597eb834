// ik-verify's SVG report: the workspace, one panel per limb.
#include "verify_suite/svg_report.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "verify/text.h"
#include "verify_suite/report_format.h"
#include "verify_suite/summary.h"

namespace ik::verify {
namespace {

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
  std::vector<CaseKindSummary> kind_rows = SummarizeCaseKinds(results);
  kind_rows.pop_back();  // the total row
  std::vector<std::string> kinds;
  for (const CaseKindSummary& s : kind_rows) {
    if (s.cases == 0) continue;
    kinds.push_back(text::Cat(CaseKindName(s.kind), " ", s.cases, " (",
                              s.failed, " failed)"));
  }
  svg << "<text class=\"features\" x=\"8\" y=\"54\" font-size=\"10\">"
      << Escape(text::Cat("features: ", text::Join(kinds, ", "),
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
