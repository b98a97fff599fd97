// Group statistics of learned joint weights and the HTML report.
#include <mobimo/core/xml_escape.hpp>
#include <mobimo/motor/study.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mobimo::motor {

std::string subjectOfFile(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  return stem.substr(0, stem.find('_'));
}

StudyResult analyzeStudy(const std::vector<StudyGroup>& groups,
                         const std::map<std::string, double>& scores) {
  if (groups.empty()) throw std::invalid_argument("analyzeStudy: no groups");
  StudyResult result;
  for (const StudyGroup& g : groups) {
    if (g.trials.size() < 2)
      throw std::invalid_argument("analyzeStudy: group " + g.name + " needs at least 2 trials");
    result.groups.push_back(g.name);
  }
  for (int j = 0; j < kUpperBodyDof; ++j) {
    JointStatistics s;
    s.name = upperBodyJointNames()[static_cast<size_t>(j)];
    std::vector<std::vector<double>> values;
    for (const StudyGroup& g : groups) {
      std::vector<double> v;
      for (const TrialWeights& t : g.trials) v.push_back(t.weights[j]);
      s.mean[g.name] = mean(v);
      s.sd[g.name] = sampleStandardDeviation(v);
      values.push_back(std::move(v));
    }
    if (values.size() >= 2) {
      s.t_test = welchTTest(values[0], values[1]);
      s.anova = oneWayAnova(values);
    }
    if (!scores.empty()) {
      // per-subject mean weight against the subject's score
      std::map<std::string, std::pair<double, int>> by_subject;
      for (const StudyGroup& g : groups)
        for (const TrialWeights& t : g.trials) {
          auto& entry = by_subject[t.subject];
          entry.first += t.weights[j];
          entry.second += 1;
        }
      std::vector<double> x, y;
      for (const auto& [subject, entry] : by_subject) {
        const auto score = scores.find(subject);
        if (score == scores.end()) continue;
        x.push_back(entry.first / entry.second);
        y.push_back(score->second);
      }
      if (x.size() >= 3) s.score_correlation = pearsonCorrelation(x, y);
    }
    result.joints.push_back(std::move(s));
  }
  return result;
}

std::map<std::string, double> readScores(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read");
  std::map<std::string, double> scores;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const size_t comma = line.find(',');
    if (comma == std::string::npos)
      throw std::invalid_argument(path + ":" + std::to_string(number) + ": expected subject,score");
    std::string subject = line.substr(0, comma);
    subject.erase(0, subject.find_first_not_of(" \t"));
    subject.erase(subject.find_last_not_of(" \t") + 1);
    const std::string value = line.substr(comma + 1);
    char* end = nullptr;
    const double score = std::strtod(value.c_str(), &end);
    const bool numeric = end != value.c_str() && std::isfinite(score);
    if (!numeric) {
      if (number == 1) continue;  // header
      throw std::invalid_argument(path + ":" + std::to_string(number) + ": score '" + value +
                                  "' is not a number");
    }
    scores[subject] = score;
  }
  return scores;
}

namespace {

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};

std::string number(double v, int precision = 3) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  std::ostringstream out;
  out.precision(precision);
  out << v;
  return out.str();
}

std::string escape(const std::string& s) {
  return core::escapeXml(s);
}

// Fig. 3.5: mean +- SD of every joint weight, one bar per group
std::string weightsChart(const StudyResult& r) {
  const double width = 980, height = 360, left = 50, bottom = 300, top = 20;
  double top_value = 0.0;
  for (const auto& j : r.joints)
    for (const auto& g : r.groups) top_value = std::max(top_value, j.mean.at(g) + j.sd.at(g));
  top_value = top_value > 0 ? top_value * 1.1 : 1.0;
  const double slot = (width - left - 10) / static_cast<double>(r.joints.size());
  const double bar = 0.8 * slot / static_cast<double>(r.groups.size());
  auto y = [&](double v) { return bottom - (bottom - top) * v / top_value; };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  for (int tick = 0; tick <= 4; ++tick) {
    const double v = top_value * tick / 4.0;
    svg << "<line x1=\"" << left << "\" x2=\"" << width - 10 << "\" y1=\"" << y(v) << "\" y2=\""
        << y(v) << "\" stroke=\"#ddd\"/><text x=\"" << left - 5 << "\" y=\"" << y(v) + 4
        << "\" text-anchor=\"end\">" << number(v, 2) << "</text>\n";
  }
  for (size_t i = 0; i < r.joints.size(); ++i) {
    const auto& j = r.joints[i];
    const double x0 = left + slot * static_cast<double>(i) + 0.1 * slot;
    for (size_t g = 0; g < r.groups.size(); ++g) {
      const double m = j.mean.at(r.groups[g]), sd = j.sd.at(r.groups[g]);
      const double x = x0 + bar * static_cast<double>(g);
      svg << "<rect x=\"" << x << "\" y=\"" << y(m) << "\" width=\"" << bar * 0.9 << "\" height=\""
          << bottom - y(m) << "\" fill=\"" << kColors[g % 5] << "\"><title>" << escape(j.name)
          << " " << escape(r.groups[g]) << ": " << number(m) << " +- " << number(sd)
          << "</title></rect>\n";
      const double cx = x + bar * 0.45;
      svg << "<line x1=\"" << cx << "\" x2=\"" << cx << "\" y1=\"" << y(std::max(0.0, m - sd))
          << "\" y2=\"" << y(m + sd) << "\" stroke=\"#000\"/>\n";
    }
    svg << "<text transform=\"translate(" << x0 + 0.4 * slot << "," << bottom + 8
        << ") rotate(60)\">" << escape(j.name) << "</text>\n";
  }
  svg << "<line x1=\"" << left << "\" x2=\"" << width - 10 << "\" y1=\"" << bottom << "\" y2=\""
      << bottom << "\" stroke=\"#000\"/>\n";
  for (size_t g = 0; g < r.groups.size(); ++g)
    svg << "<rect x=\"" << width - 200 << "\" y=\"" << top + 16 * static_cast<double>(g)
        << "\" width=\"10\" height=\"10\" fill=\"" << kColors[g % 5] << "\"/><text x=\""
        << width - 185 << "\" y=\"" << top + 9 + 16 * static_cast<double>(g) << "\">"
        << escape(r.groups[g]) << "</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

// Fig. 3.6: t statistic per joint; bars coloured by significance (p < 0.05, p < 0.025)
std::string tTestChart(const StudyResult& r) {
  const double width = 980, height = 360, left = 50, mid = 160, half = 130;
  double scale = 1.0;
  for (const auto& j : r.joints)
    if (std::isfinite(j.t_test.t)) scale = std::max(scale, std::abs(j.t_test.t));
  scale *= 1.1;
  const double slot = (width - left - 10) / static_cast<double>(r.joints.size());
  auto y = [&](double t) { return mid - half * std::clamp(t, -scale, scale) / scale; };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  svg << "<line x1=\"" << left << "\" x2=\"" << width - 10 << "\" y1=\"" << mid << "\" y2=\"" << mid
      << "\" stroke=\"#000\"/>\n";
  for (int tick = -2; tick <= 2; ++tick) {
    const double t = scale * tick / 2.0;
    svg << "<text x=\"" << left - 5 << "\" y=\"" << y(t) + 4 << "\" text-anchor=\"end\">"
        << number(t, 2) << "</text>\n";
  }
  for (size_t i = 0; i < r.joints.size(); ++i) {
    const auto& j = r.joints[i];
    const double x = left + slot * static_cast<double>(i) + 0.2 * slot;
    const double t = std::isfinite(j.t_test.t) ? j.t_test.t : std::copysign(scale, j.t_test.t);
    const char* color = j.t_test.p < 0.025 ? "#08306b" : j.t_test.p < 0.05 ? "#4292c6" : "#bbb";
    svg << "<rect x=\"" << x << "\" y=\"" << std::min(y(t), mid) << "\" width=\"" << 0.6 * slot
        << "\" height=\"" << std::abs(y(t) - mid) << "\" fill=\"" << color << "\"><title>"
        << escape(j.name) << ": t = " << number(j.t_test.t) << ", df = " << number(j.t_test.df)
        << ", p = " << number(j.t_test.p) << "</title></rect>\n";
    if (j.t_test.p < 0.05)
      svg << "<text x=\"" << x + 0.3 * slot << "\" y=\"" << (t >= 0 ? y(t) - 4 : y(t) + 12)
          << "\" text-anchor=\"middle\">" << (j.t_test.p < 0.025 ? "**" : "*") << "</text>\n";
    svg << "<text transform=\"translate(" << x + 0.3 * slot << "," << mid + half + 12
        << ") rotate(60)\">" << escape(j.name) << "</text>\n";
  }
  svg << "<text x=\"" << width - 260
      << "\" y=\"20\">* p &lt; 0.05, ** p &lt; 0.025 (Welch, two-sided)</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace

std::string studyReportHtml(const StudyResult& r, const std::vector<StudyGroup>& groups) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>mobimo motor study</title>"
          "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
          "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
          "th:first-child,td:first-child{text-align:left}</style></head><body>\n";
  html << "<h1>Joint weights of the motor control study</h1>\n<p>";
  for (const StudyGroup& g : groups)
    html << escape(g.name) << ": " << g.trials.size() << " recordings. ";
  html << "Weights learned with the weighted damped least-squares controller and Algorithms 1-2 "
          "(w = 1, w_inc = 0.8, incScaleFactor = 0.8, rmse_thr = 0.02, drmse_thr = 0.001, "
          "maxIter = 10)";
  const auto used = [&](LearningMethod method) {
    return std::any_of(groups.begin(), groups.end(), [method](const StudyGroup& g) {
      return std::any_of(g.trials.begin(), g.trials.end(),
                         [method](const TrialWeights& t) { return t.learned.method == method; });
    });
  };
  if (used(LearningMethod::Refined))
    html << ", refined by a pattern search on the mean joint residual";
  if (used(LearningMethod::LeastSquares))
    html << ", refined by Levenberg-Marquardt on the joint trajectories";
  html << ".</p>\n";
  html << "<h2>Average joint weights per group (cf. seed Fig. 3.5)</h2>\n" << weightsChart(r);
  if (r.groups.size() >= 2)
    html << "<h2>Welch t-test " << escape(r.groups[0]) << " vs " << escape(r.groups[1])
         << " (cf. seed Fig. 3.6)</h2>\n"
         << tTestChart(r);
  html << "<h2>Statistics</h2>\n<table><tr><th>joint</th>";
  for (const auto& g : r.groups) html << "<th>" << escape(g) << " mean</th><th>sd</th>";
  html << "<th>t</th><th>df</th><th>p</th><th>ANOVA F</th><th>ANOVA p</th><th>r(score)</th>"
          "<th>p(r)</th></tr>\n";
  for (const auto& j : r.joints) {
    html << "<tr><td>" << escape(j.name) << "</td>";
    for (const auto& g : r.groups)
      html << "<td>" << number(j.mean.at(g)) << "</td><td>" << number(j.sd.at(g)) << "</td>";
    html << "<td>" << number(j.t_test.t) << "</td><td>" << number(j.t_test.df) << "</td><td>"
         << number(j.t_test.p) << "</td><td>" << number(j.anova.f) << "</td><td>"
         << number(j.anova.p) << "</td><td>"
         << (j.score_correlation.n ? number(j.score_correlation.r) : "-") << "</td><td>"
         << (j.score_correlation.n ? number(j.score_correlation.p) : "-") << "</td></tr>\n";
  }
  html << "</table>\n<h2>Recordings</h2>\n<table><tr><th>file</th><th>group</th><th>subject</th>"
          "<th>tracking error [cm]</th><th>joint RMSE [rad]</th><th>runtime [s]</th></tr>\n";
  for (const StudyGroup& g : groups)
    for (const TrialWeights& t : g.trials)
      html << "<tr><td>" << escape(std::filesystem::path(t.file).filename().string()) << "</td><td>"
           << escape(g.name) << "</td><td>" << escape(t.subject) << "</td><td>"
           << number(t.tracking_error_m * 100) << "</td><td>" << number(t.joint_rmse_rad)
           << "</td><td>" << number(t.runtime_s) << "</td></tr>\n";
  html << "</table>\n</body></html>\n";
  return html.str();
}

}  // namespace mobimo::motor
