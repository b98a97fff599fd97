#include <mobimo/core/xml_escape.hpp>
#include <mobimo/imitation/imitation_report.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>

namespace mobimo::imitation {
namespace {

std::string escape(const std::string& text) {
  return core::escapeXml(text);
}

std::string number(double value, int digits = 3) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

struct Series {
  std::string name;
  std::string colour;
  std::function<double(const FrameResult&)> value;
};

// One line plot over frame numbers; bands shade the frames where `band` is true.
std::string plot(const std::string& title, const std::string& unit,
                 const std::vector<FrameResult>& frames, const std::vector<Series>& series,
                 const std::function<int(const FrameResult&)>& band = {}) {
  const double width = 900, height = 220, left = 60, right = 20, top = 30, bottom = 35;
  const double plot_w = width - left - right, plot_h = height - top - bottom;
  double lo = 0.0, hi = 0.0;
  for (const FrameResult& f : frames)
    for (const Series& s : series) {
      const double v = s.value(f);
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  if (hi - lo < 1e-9) hi = lo + 1.0;
  const double n = std::max<double>(1.0, static_cast<double>(frames.size()) - 1.0);
  const auto x = [&](size_t i) { return left + plot_w * static_cast<double>(i) / n; };
  const auto y = [&](double v) { return top + plot_h * (1.0 - (v - lo) / (hi - lo)); };
  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height
      << "' style='font:12px sans-serif'>\n";
  svg << "<text x='" << left << "' y='18' font-weight='bold'>" << escape(title) << "</text>\n";
  if (band) {
    const char* colours[] = {"none", "#cfe8ff", "#ffe0c2"};
    for (size_t i = 0; i < frames.size(); ++i) {
      const int b = band(frames[i]);
      if (b <= 0) continue;
      svg << "<rect x='" << number(x(i) - 0.5 * plot_w / n, 1) << "' y='" << top << "' width='"
          << number(std::max(1.0, plot_w / n), 1) << "' height='" << plot_h << "' fill='"
          << colours[std::min(b, 2)] << "'/>\n";
    }
  }
  svg << "<rect x='" << left << "' y='" << top << "' width='" << plot_w << "' height='" << plot_h
      << "' fill='none' stroke='#888'/>\n";
  for (int t = 0; t <= 4; ++t) {
    const double v = lo + (hi - lo) * t / 4.0;
    svg << "<text x='" << left - 5 << "' y='" << number(y(v) + 4, 1) << "' text-anchor='end'>"
        << number(v, 2) << "</text>\n";
  }
  svg << "<text x='" << left + plot_w / 2 << "' y='" << height - 5
      << "' text-anchor='middle'>frame (" << escape(unit) << ")</text>\n";
  double legend_x = left + 250;
  for (const Series& s : series) {
    svg << "<polyline fill='none' stroke='" << s.colour << "' stroke-width='1.5' points='";
    for (size_t i = 0; i < frames.size(); ++i)
      svg << number(x(i), 1) << ',' << number(y(s.value(frames[i])), 1) << ' ';
    svg << "'/>\n<text x='" << legend_x << "' y='18' fill='" << s.colour << "'>" << escape(s.name)
        << "</text>\n";
    legend_x += 130;
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace

std::string imitationReportHtml(const std::string& title, const std::vector<FrameResult>& frames,
                                const ImitationSummary& s) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>mobimo imitate: "
       << escape(title) << "</title>\n<style>body{font-family:sans-serif;margin:2em}"
       << "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 8px;"
       << "text-align:right}</style></head><body>\n";
  html << "<h1>Imitation of " << escape(title) << "</h1>\n";
  html << "<table><tr><th>frames</th><th>rate [Hz]</th><th>mean [ms]</th><th>p50 [ms]</th>"
       << "<th>p99 [ms]</th><th>max [ms]</th><th>IK iterations mean / max</th>"
       << "<th>hand error [cm]</th><th>foot error [cm]</th><th>unstable frames</th>"
       << "<th>held frames</th><th>min margin [cm]</th><th>support changes</th>"
       << "<th>single-support frames</th></tr>\n<tr><td>" << s.frames << "</td><td>"
       << number(s.rate_hz, 1) << "</td><td>" << number(s.mean_ms) << "</td><td>"
       << number(s.p50_ms) << "</td><td>" << number(s.p99_ms) << "</td><td>" << number(s.max_ms)
       << "</td><td>" << number(s.ik_iters_mean, 1) << " / " << s.ik_iters_max << "</td><td>"
       << number(s.hand_err_cm, 2) << "</td><td>" << number(s.foot_err_cm, 2) << "</td><td>"
       << s.unstable_frames << "</td><td>" << s.held_frames << "</td><td>"
       << number(s.min_stability_margin_cm, 2) << "</td><td>" << s.support_changes << "</td><td>"
       << s.single_support_frames << "</td></tr></table>\n";
  html << "<p>Posture mapping " << number(s.mapping_mean_ms) << " ms, stabilization "
       << number(s.stabilization_mean_ms) << " ms per frame on average (one core). Errors: "
       << "generated vs mapped end-effector positions (seed section 2.7.1). Shaded: robot in "
       << "left (blue) / right (orange) single support.</p>\n";
  const auto support_band = [](const FrameResult& f) {
    return f.robot_support == SupportMode::Left ? 1 : f.robot_support == SupportMode::Right ? 2 : 0;
  };
  html << plot("Hand position error (Fig. 2.9)", "cm", frames,
               {{"left hand", "#1f77b4", [](const FrameResult& f) { return 100 * f.error[0]; }},
                {"right hand", "#d62728", [](const FrameResult& f) { return 100 * f.error[1]; }}},
               support_band);
  html << plot("Foot position error (Fig. 2.10)", "cm", frames,
               {{"left foot", "#1f77b4", [](const FrameResult& f) { return 100 * f.error[2]; }},
                {"right foot", "#d62728", [](const FrameResult& f) { return 100 * f.error[3]; }}},
               support_band);
  html << plot(
      "CoM offset, human vs robot (Fig. 2.11)", "0 = left foot, 1 = right foot", frames,
      {{"human", "#2ca02c", [](const FrameResult& f) { return f.human_offset; }},
       {"robot target", "#9467bd", [](const FrameResult& f) { return f.robot_offset; }},
       {"robot achieved", "#8c564b", [](const FrameResult& f) { return f.achieved_offset; }}},
      support_band);
  html << plot("Support phases", "0 double, 1 left, 2 right", frames,
               {{"human", "#2ca02c",
                 [](const FrameResult& f) { return static_cast<double>(f.human_support); }},
                {"robot", "#9467bd",
                 [](const FrameResult& f) { return static_cast<double>(f.robot_support); }}});
  html << plot(
      "Per-frame latency (Table 2.1)", "ms", frames,
      {{"total", "#333333", [](const FrameResult& f) { return f.total_ms; }},
       {"mapping", "#1f77b4", [](const FrameResult& f) { return f.mapping_ms; }},
       {"stabilization", "#ff7f0e", [](const FrameResult& f) { return f.stabilization_ms; }}});
  html << plot(
      "Static stability margin", "cm", frames,
      {{"margin", "#17becf", [](const FrameResult& f) { return 100 * f.stability.margin_m; }}},
      support_band);
  html << "</body></html>\n";
  return html.str();
}

void writeImitationReport(const std::string& path, const std::string& title,
                          const std::vector<FrameResult>& frames, const ImitationSummary& summary) {
  std::ofstream out(path);
  if (!out) throw ImitationError(path + ": cannot write report");
  out << imitationReportHtml(title, frames, summary);
  if (!out) throw ImitationError(path + ": error writing report");
}

}  // namespace mobimo::imitation
