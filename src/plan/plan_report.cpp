// HTML report of a planner benchmark (seed Figs. 5.5 and 5.6): inline SVG written here, no
// script, no external file, so the page reads in any browser (and offline).
#include <mobimo/core/xml_escape.hpp>
#include <mobimo/plan/plan_benchmark.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace mobimo::plan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string escape(const std::string& s) {
  return core::escapeXml(s);
}

std::string fmt(double v, int precision = 3) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

/// Distinct colours (Okabe-Ito, then a few more), by planner index.
const char* colour(std::size_t i) {
  static const char* palette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9",
                                  "#000000", "#F0E442", "#999999", "#882255", "#44AA99", "#117733"};
  return palette[i % (sizeof(palette) / sizeof(palette[0]))];
}

struct Series {
  std::string name;
  std::string colour;
  std::vector<std::pair<double, double>> points;  ///< (x, y), drawn as a polyline
  bool step = false;                              ///< draw as a right-continuous step function
  std::vector<std::pair<double, double>> band;    ///< optional (y_low, y_high) per point
};

/// A line plot in SVG with axes, ticks, optional log x axis, legend, horizontal guides.
class SvgPlot {
 public:
  SvgPlot(std::string title, std::string x_label, std::string y_label, bool log_x,
          bool log_y = false)
      : title_(std::move(title)),
        x_label_(std::move(x_label)),
        y_label_(std::move(y_label)),
        log_x_(log_x),
        log_y_(log_y) {}

  void setX(double lo, double hi) { x_lo_ = lo, x_hi_ = hi; }
  void setY(double lo, double hi) { y_lo_ = lo, y_hi_ = hi; }
  void add(Series s) { series_.push_back(std::move(s)); }
  void guide(double y, const std::string& label) { guides_.emplace_back(y, label); }

  std::string svg() const {
    double xl = x_lo_, xh = x_hi_, yl = y_lo_, yh = y_hi_;
    if (!(xh > xl)) xh = xl + 1;
    if (!(yh > yl)) yh = yl + 1;
    const double left = 62, right = 170, top = 28, bottom = 46;
    const double w = kWidth - left - right, h = kHeight - top - bottom;
    const auto tx = [&](double x) {
      const double f = log_x_ ? (std::log10(std::max(x, xl)) - std::log10(xl)) /
                                    (std::log10(xh) - std::log10(xl))
                              : (x - xl) / (xh - xl);
      return left + std::clamp(f, 0.0, 1.0) * w;
    };
    const auto ty = [&](double y) {
      const double f = log_y_ ? (std::log10(std::max(y, yl)) - std::log10(yl)) /
                                    (std::log10(yh) - std::log10(yl))
                              : (y - yl) / (yh - yl);
      return top + (1 - std::clamp(f, 0.0, 1.0)) * h;
    };
    std::ostringstream s;
    s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kWidth << "' height='" << kHeight
      << "' viewBox='0 0 " << kWidth << ' ' << kHeight
      << "' font-family='sans-serif' font-size='11'>\n";
    s << "<title>" << escape(title_) << "</title>\n";
    s << "<text x='" << left << "' y='16' font-size='13' font-weight='bold'>" << escape(title_)
      << "</text>\n";
    s << "<rect x='" << left << "' y='" << top << "' width='" << w << "' height='" << h
      << "' fill='none' stroke='#444'/>\n";
    // ticks
    const std::vector<double> xticks = log_x_ ? decades(xl, xh) : niceTicks(xl, xh);
    const std::vector<double> yticks = log_y_ ? decades(yl, yh) : niceTicks(yl, yh);
    for (const double x : xticks) {
      s << "<line x1='" << tx(x) << "' y1='" << top << "' x2='" << tx(x) << "' y2='" << top + h
        << "' stroke='#ddd'/>\n";
      s << "<text x='" << tx(x) << "' y='" << top + h + 14 << "' text-anchor='middle'>" << fmt(x)
        << "</text>\n";
    }
    for (const double y : yticks) {
      s << "<line x1='" << left << "' y1='" << ty(y) << "' x2='" << left + w << "' y2='" << ty(y)
        << "' stroke='#ddd'/>\n";
      s << "<text x='" << left - 5 << "' y='" << ty(y) + 4 << "' text-anchor='end'>" << fmt(y)
        << "</text>\n";
    }
    s << "<text x='" << left + w / 2 << "' y='" << kHeight - 8 << "' text-anchor='middle'>"
      << escape(x_label_) << "</text>\n";
    s << "<text transform='translate(14," << top + h / 2 << ") rotate(-90)' text-anchor='middle'>"
      << escape(y_label_) << "</text>\n";
    for (const auto& [y, label] : guides_) {
      s << "<line x1='" << left << "' y1='" << ty(y) << "' x2='" << left + w << "' y2='" << ty(y)
        << "' stroke='#C00' stroke-dasharray='5,3'/>\n";
      s << "<text x='" << left + 4 << "' y='" << ty(y) - 3 << "' fill='#C00'>" << escape(label)
        << "</text>\n";
    }
    // series
    for (const Series& se : series_) {
      if (se.points.empty()) continue;
      if (!se.band.empty()) {
        s << "<polygon fill='" << se.colour << "' fill-opacity='0.15' stroke='none' points='";
        for (std::size_t i = 0; i < se.points.size(); ++i)
          s << tx(se.points[i].first) << ',' << ty(se.band[i].second) << ' ';
        for (std::size_t i = se.points.size(); i-- > 0;)
          s << tx(se.points[i].first) << ',' << ty(se.band[i].first) << ' ';
        s << "'/>\n";
      }
      s << "<polyline fill='none' stroke='" << se.colour << "' stroke-width='1.8' points='";
      for (std::size_t i = 0; i < se.points.size(); ++i) {
        if (se.step && i > 0)
          s << tx(se.points[i].first) << ',' << ty(se.points[i - 1].second) << ' ';
        s << tx(se.points[i].first) << ',' << ty(se.points[i].second) << ' ';
      }
      s << "'/>\n";
      if (se.points.size() == 1)
        s << "<circle cx='" << tx(se.points[0].first) << "' cy='" << ty(se.points[0].second)
          << "' r='3' fill='" << se.colour << "'/>\n";
    }
    // legend
    double ly = top + 6;
    for (const Series& se : series_) {
      s << "<line x1='" << left + w + 10 << "' y1='" << ly << "' x2='" << left + w + 28 << "' y2='"
        << ly << "' stroke='" << se.colour << "' stroke-width='3'/>\n";
      s << "<text x='" << left + w + 32 << "' y='" << ly + 4 << "'>" << escape(se.name)
        << (se.points.empty() ? " (none)" : "") << "</text>\n";
      ly += 15;
    }
    s << "</svg>\n";
    return s.str();
  }

 private:
  static constexpr double kWidth = 620, kHeight = 300;

  static std::vector<double> decades(double lo, double hi) {
    std::vector<double> ticks;
    for (double d = std::pow(10.0, std::floor(std::log10(lo))); d <= hi * 1.0001; d *= 10)
      if (d >= lo * 0.9999) ticks.push_back(d);
    return ticks;
  }

  static std::vector<double> niceTicks(double lo, double hi) {
    const double span = hi - lo;
    const double raw = span / 5;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (const double m : {1.0, 2.0, 5.0, 10.0})
      if (raw <= m * mag) {
        step = m * mag;
        break;
      }
    std::vector<double> ticks;
    for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * span; t += step)
      ticks.push_back(std::abs(t) < 1e-12 * span ? 0.0 : t);
    return ticks;
  }

  std::string title_, x_label_, y_label_;
  bool log_x_ = false, log_y_ = false;
  double x_lo_ = 0, x_hi_ = 1, y_lo_ = 0, y_hi_ = 1;
  std::vector<Series> series_;
  std::vector<std::pair<double, std::string>> guides_;
};

struct Run {
  double first = kInf;                             ///< first solution [s]
  double cost = kInf;                              ///< at the budget
  std::vector<std::pair<double, double>> history;  ///< (time, best cost)
  nlohmann::json deviation;
};

/// Time at which a run's best cost first dropped to <= c (inf if never).
double timeToCost(const Run& r, double c) {
  for (const auto& [t, cost] : r.history)
    if (cost <= c + 1e-12) return t;
  return kInf;
}

double number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : kInf;
}

}  // namespace

std::string planBenchmarkReportHtml(const nlohmann::json& summary, const nlohmann::json& records) {
  const std::string scene = summary.value("scene", std::string("?"));
  const double budget = summary.value("time_s", 1.0);
  std::vector<std::string> names;
  for (const nlohmann::json& p : summary.at("planners")) names.push_back(p.at("name"));
  // successful (valid) runs per planner
  std::map<std::string, std::vector<Run>> runs;
  std::map<std::string, int> done;
  for (const nlohmann::json& r : records) {
    const std::string name = r.at("planner");
    ++done[name];
    if (!(r.value("solved", false) && r.value("valid", false))) continue;
    Run run;
    run.first = number(r, "first_solution_s");
    run.cost = number(r, "cost");
    for (const nlohmann::json& h : r.at("history"))
      run.history.emplace_back(h.at(0).get<double>(), h.at(1).get<double>());
    if (run.history.empty() && std::isfinite(run.first))
      run.history.emplace_back(run.first, run.cost);
    run.deviation = r.value("deviation", nlohmann::json());
    runs[name].push_back(std::move(run));
  }

  // cost range over all successful runs, time range from the fastest first solution
  double c_lo = kInf, c_hi = 0, t_lo = budget;
  for (const auto& [name, list] : runs)
    for (const Run& r : list) {
      c_lo = std::min(c_lo, r.cost);
      for (const auto& h : r.history) c_hi = std::max(c_hi, h.second);
      t_lo = std::min(t_lo, r.first);
    }
  if (!std::isfinite(c_lo)) c_lo = 0, c_hi = 1;
  c_hi = std::max(c_hi, c_lo * 1.01 + 1e-9);
  c_lo = std::floor(c_lo * 0.95 * 10) / 10;
  const double t_min = std::pow(10.0, std::floor(std::log10(std::max(t_lo, 1e-5))));
  const int cost_levels = 60;

  SvgPlot success_vs_cost("Success vs desired cost", "desired solution cost c",
                          "runs with cost <= c at the budget [%]", false);
  success_vs_cost.setX(c_lo, c_hi);
  success_vs_cost.setY(0, 100);
  SvgPlot time_vs_cost("Time to reach a cost", "solution cost c",
                       "mean time until cost <= c [s] (log; runs that reach it)", false, true);
  time_vs_cost.setX(c_lo, c_hi);
  time_vs_cost.setY(t_min, budget);
  SvgPlot success_vs_time("Success vs planning time", "planning time t [s] (log)",
                          "runs with a solution by t [%]", true);
  success_vs_time.setX(t_min, budget);
  success_vs_time.setY(0, 100);

  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& name = names[i];
    const std::vector<Run>& list = runs[name];
    const double n = std::max(1, done[name]);
    Series a{name, colour(i), {}, true, {}}, b{name, colour(i), {}, false, {}},
        c{name, colour(i), {}, true, {}};
    if (!list.empty()) {
      for (int k = 0; k <= cost_levels; ++k) {
        const double level = c_lo + (c_hi - c_lo) * k / cost_levels;
        const auto reached = std::count_if(list.begin(), list.end(),
                                           [&](const Run& r) { return r.cost <= level + 1e-12; });
        a.points.emplace_back(level, 100.0 * static_cast<double>(reached) / n);
        double sum = 0;
        int count = 0;
        for (const Run& r : list)
          if (const double t = timeToCost(r, level); std::isfinite(t)) sum += t, ++count;
        if (count > 0) b.points.emplace_back(level, sum / count);
      }
      std::vector<double> firsts;
      for (const Run& r : list) firsts.push_back(r.first);
      std::sort(firsts.begin(), firsts.end());
      c.points.emplace_back(t_min, 0.0);
      for (std::size_t k = 0; k < firsts.size(); ++k)
        c.points.emplace_back(std::max(firsts[k], t_min), 100.0 * static_cast<double>(k + 1) / n);
      c.points.emplace_back(budget, 100.0 * static_cast<double>(firsts.size()) / n);
    }
    success_vs_cost.add(std::move(a));
    time_vs_cost.add(std::move(b));
    success_vs_time.add(std::move(c));
  }

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>mobimo bench plan: "
       << escape(scene) << "</title>\n<style>body{font-family:sans-serif;max-width:1300px;"
       << "margin:1em auto}table{border-collapse:collapse}td,th{border:1px solid #bbb;"
       << "padding:2px 8px;text-align:right}th{background:#eee}td:first-child{text-align:left}"
       << "figure{display:inline-block;margin:4px}</style></head><body>\n";
  html << "<h1>Planner benchmark: " << escape(scene) << "</h1>\n<p>" << summary.value("runs", 0)
       << " runs per planner, " << fmt(budget) << " s per run, base seed "
       << summary.value("seed", 0) << ", " << summary.value("shards", 1)
       << " process(es). Success = an exact solution that passes the independent validator. "
       << "Cost = prismatic + revolute path length. Figures as in the seed's Fig. 5.5 (rows 2-4) "
       << "and Fig. 5.6.</p>\n";
  html << "<table><tr><th>planner</th><th>space / mode</th><th>runs</th><th>success</th>"
       << "<th>first solution [s], median</th><th>first solution CPU [s], median</th>"
       << "<th>cost at budget, median</th>"
       << "<th>tree cost (no shortcut), median</th><th>OMPL simplified, median</th>"
       << "<th>invalid paths</th></tr>\n";
  for (const nlohmann::json& p : summary.at("planners")) {
    const auto cell = [&](const char* key) {
      return p.contains(key) && p[key].is_number() ? fmt(p[key].get<double>(), 4)
                                                   : std::string("-");
    };
    html << "<tr><td>" << escape(p.at("name").get<std::string>()) << "</td><td>"
         << escape(p.value("space", p.value("mode", std::string()))) << "</td><td>"
         << p.value("runs_done", 0) << "</td><td>" << p.value("successes", 0) << "</td><td>"
         << cell("first_solution_s_median") << "</td><td>" << cell("first_solution_cpu_s_median")
         << "</td><td>" << cell("cost_at_budget_median") << "</td><td>"
         << cell("tree_cost_at_budget_median") << "</td><td>" << cell("simplified_cost_median")
         << "</td><td>" << p.value("invalid_paths", 0) << "</td></tr>\n";
  }
  html << "</table>\n<h2>Fig. 5.5: success and cost</h2>\n";
  for (const SvgPlot* plot : {&success_vs_cost, &time_vs_cost, &success_vs_time})
    html << "<figure>" << plot->svg() << "</figure>\n";

  // Fig. 5.6: mean +- SD of each constrained coordinate along the normalized path
  bool any_deviation = false;
  std::string deviation_html;
  if (summary.contains("constraint") && summary["constraint"].is_object()) {
    const nlohmann::json& con = summary["constraint"];
    const std::vector<std::string> coords = con.at("coordinates");
    for (std::size_t ci = 0; ci < coords.size(); ++ci) {
      const bool angle = coords[ci] == "roll" || coords[ci] == "pitch" || coords[ci] == "yaw";
      const double scale = angle ? 180.0 / std::numbers::pi : 100.0;
      const std::string unit = angle ? "deg" : "cm";
      SvgPlot plot("Deviation of " + coords[ci] + " along the path (mean +- SD)",
                   "normalized path length s", coords[ci] + " - task frame [" + unit + "]", false);
      const double lo = con.at("lower").at(ci).get<double>() * scale;
      const double hi = con.at("upper").at(ci).get<double>() * scale;
      plot.setX(0, 1);
      const double margin = 0.25 * (hi - lo);
      plot.setY(lo - margin, hi + margin);
      plot.guide(lo, "bound " + fmt(lo));
      plot.guide(hi, "bound " + fmt(hi));
      for (std::size_t i = 0; i < names.size(); ++i) {
        Series se{names[i], colour(i), {}, false, {}};
        std::vector<std::vector<double>> samples;
        std::vector<double> s_axis;
        for (const Run& r : runs[names[i]]) {
          if (!r.deviation.is_object()) continue;
          const nlohmann::json& values = r.deviation.at("values");
          if (s_axis.empty()) s_axis = r.deviation.at("s").get<std::vector<double>>();
          if (values.size() != s_axis.size()) continue;
          if (samples.empty()) samples.resize(s_axis.size());
          for (std::size_t k = 0; k < values.size(); ++k)
            samples[k].push_back(values[k].at(ci).get<double>() * scale);
        }
        for (std::size_t k = 0; k < samples.size(); ++k) {
          const auto& v = samples[k];
          double mean = 0, var = 0;
          for (const double x : v) mean += x;
          mean /= static_cast<double>(v.size());
          for (const double x : v) var += (x - mean) * (x - mean);
          const double sd = v.size() > 1 ? std::sqrt(var / static_cast<double>(v.size() - 1)) : 0;
          se.points.emplace_back(s_axis[k], mean);
          se.band.emplace_back(mean - sd, mean + sd);
          any_deviation = true;
        }
        plot.add(std::move(se));
      }
      deviation_html += "<figure>" + plot.svg() + "</figure>\n";
    }
  }
  if (any_deviation)
    html << "<h2>Fig. 5.6: constrained task coordinates along the path</h2>\n" << deviation_html;
  html << "</body></html>\n";
  return html.str();
}

}  // namespace mobimo::plan
