// The planner benchmark: JSON summary and OMPL's benchmark log format (parsed back here the way
// ompl_benchmark_statistics.py reads it).
#include <mobimo/plan/plan_benchmark.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace mobimo;

namespace {

std::vector<std::string> split(const std::string& s, const std::string& sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t p; (p = s.find(sep, start)) != std::string::npos; start = p + sep.size())
    out.push_back(s.substr(start, p - start));
  out.push_back(s.substr(start));
  return out;
}

std::string firstToken(const std::string& line) {
  return line.substr(0, line.find(' '));
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

TEST(PlanBenchmark, PlannerListParsing) {
  EXPECT_EQ(plan::parsePlannerList("bi2rrtstar, ompl:RRTstar").size(), 2u);
  EXPECT_EQ(plan::parsePlannerList("all").size(), 12u);
  EXPECT_EQ(plan::parsePlannerList("bi2rrtstar_faithful,bi2rrtstar_noshortcut").size(), 2u);
  EXPECT_THROW(plan::parsePlannerList("bi2rrtstar,prm"), std::invalid_argument);
  // ablation suffixes of ours (_fs<step> last)
  EXPECT_EQ(
      plan::parsePlannerList("bi2rrtstar_shortstep,bi2rrtstar_nobp_fs3,rrt_connect_fs0.5").size(),
      3u);
  for (const char* bad : {"bi2rrtstar_fs", "bi2rrtstar_fs3x", "bi2rrtstar_fs-1",
                          "bi2rrtstar_fs3_nobp", "ompl:RRTConnect_fs2"})
    EXPECT_THROW(plan::parsePlannerList(bad), std::invalid_argument) << bad;
  EXPECT_THROW(plan::parsePlannerList(""), std::invalid_argument);
}

TEST(PlanBenchmark, JsonAndOmplLogFormat) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadScene(repo + "/scenes/plan/collision_free.yaml", repo);
  const std::string log =
      (std::filesystem::temp_directory_path() / "mobimo_test_plan_benchmark.log").string();
  const std::vector<std::string> planners = {"rrt_connect", "ompl:RRTConnect", "ompl:RRTstar"};
  const nlohmann::json r = plan::runPlanBenchmark(s, planners, 2, 1.5, 5, log);
  EXPECT_EQ(r["scene"], "collision_free");
  EXPECT_EQ(r["runs"], 2);
  EXPECT_DOUBLE_EQ(r["time_s"].get<double>(), 1.5);
  ASSERT_EQ(r["planners"].size(), planners.size());
  for (std::size_t i = 0; i < planners.size(); ++i) {
    const nlohmann::json& p = r["planners"][i];
    EXPECT_EQ(p["name"], planners[i]);
    for (const char* key :
         {"success_rate", "first_solution_s_median", "cost_at_budget_median", "invalid_paths"})
      EXPECT_TRUE(p.contains(key)) << key;
    EXPECT_EQ(p["invalid_paths"], 0) << planners[i];
    EXPECT_GT(p["success_rate"].get<double>(), 0.0) << planners[i];
  }

  // parse the log back (ompl_benchmark_statistics.py, OMPL 1.5)
  std::ifstream in(log);
  ASSERT_TRUE(in.good());
  std::string line;
  auto next = [&] {
    EXPECT_TRUE(static_cast<bool>(std::getline(in, line)));
    return line;
  };
  EXPECT_EQ(next(), "OMPL version 1.5.2");
  EXPECT_EQ(next(), "Experiment mobimo_plan_collision_free");
  EXPECT_EQ(next().rfind("Running on ", 0), 0u);
  EXPECT_EQ(next().rfind("Starting at ", 0), 0u);
  for (int block = 0; block < 2; ++block) {  // setup info, cpu info
    EXPECT_EQ(next(), "<<<|");
    while (std::getline(in, line) && line.rfind("|>>>", 0) != 0) {
    }
    EXPECT_EQ(line, "|>>>");
  }
  EXPECT_EQ(next(), "5 is the random seed");
  EXPECT_EQ(next(), "1.5 seconds per run");
  EXPECT_EQ(next(), "0 MB per run");
  EXPECT_EQ(next(), "2 runs per planner");
  EXPECT_TRUE(endsWith(next(), " seconds spent to collect the data"));
  std::stod(firstToken(line));
  EXPECT_EQ(next(), "1 enum type");
  const std::vector<std::string> status = split(next(), "|");
  ASSERT_EQ(status.size(), 10u);
  EXPECT_EQ(status[0], "status");
  EXPECT_EQ(status[7], "Exact solution");
  EXPECT_EQ(next(), "3 planners");
  for (const std::string& name : planners) {
    EXPECT_EQ(next(), "geometric_" + name);
    const int common = std::stoi(firstToken(next()));
    EXPECT_TRUE(endsWith(line, " common properties"));
    for (int i = 0; i < common; ++i) EXPECT_NE(next().find(" = "), std::string::npos);
    const int nprops = std::stoi(firstToken(next()));
    EXPECT_TRUE(endsWith(line, " properties for each run"));
    std::vector<std::string> props;
    for (int i = 0; i < nprops; ++i) {
      props.push_back(next());
      const std::string type = props.back().substr(props.back().rfind(' ') + 1);
      EXPECT_TRUE(type == "REAL" || type == "INTEGER" || type == "BOOLEAN" || type == "ENUM")
          << props.back();
    }
    EXPECT_TRUE(std::is_sorted(props.begin(), props.end()));
    const auto index = [&](const std::string& prop) {
      return static_cast<std::size_t>(std::find(props.begin(), props.end(), prop) - props.begin());
    };
    ASSERT_LT(index("best cost REAL"), props.size());
    ASSERT_LT(index("path valid BOOLEAN"), props.size());
    ASSERT_LT(index("solved BOOLEAN"), props.size());
    ASSERT_LT(index("time REAL"), props.size());
    EXPECT_EQ(next(), "2 runs");
    for (int run = 0; run < 2; ++run) {
      std::vector<std::string> values = split(next(), "; ");
      ASSERT_EQ(values.size(), props.size() + 1) << line;  // trailing "; "
      EXPECT_EQ(values.back(), "");
      values.pop_back();
      for (const std::string& v : values)
        if (!v.empty() && v != "inf") std::stod(v);  // numbers (or NULL / inf)
      if (values[index("solved BOOLEAN")] == "1") {
        EXPECT_EQ(values[index("path valid BOOLEAN")], "1") << name;
      }
      EXPECT_LE(std::stod(values[index("time REAL")]), 1.5 * 1.5);
    }
    EXPECT_EQ(next(), "2 progress properties for each run");
    EXPECT_EQ(next(), "best cost REAL");
    EXPECT_EQ(next(), "time REAL");
    EXPECT_EQ(next(), "2 runs");
    for (int run = 0; run < 2; ++run) {
      std::vector<std::string> samples = split(next(), ";");
      ASSERT_GE(samples.size(), 2u);
      EXPECT_EQ(samples.back(), "");
      samples.pop_back();
      double last_t = 0;
      for (const std::string& sample : samples) {
        const std::vector<std::string> fields = split(sample, ",");
        ASSERT_EQ(fields.size(), 3u) << sample;  // "cost,time," -> trailing empty field
        EXPECT_EQ(fields[2], "");
        const double t = std::stod(fields[1]);
        EXPECT_GT(t, last_t);
        last_t = t;
        if (fields[0] != "inf") {
          EXPECT_GT(std::stod(fields[0]), 0.0);
        }
      }
    }
    EXPECT_EQ(next(), ".");
  }
  EXPECT_FALSE(static_cast<bool>(std::getline(in, line)));
  std::remove(log.c_str());
}

namespace {

/// Summary without wall times and process bookkeeping.
nlohmann::json withoutTimes(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& k = it.key();
      if (k.rfind("first_solution", 0) == 0 || k == "shards" || k == "time_s" || k == "history" ||
          k == "shard")
        continue;
      out[k] = withoutTimes(it.value());
    }
    return out;
  }
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j) out.push_back(withoutTimes(v));
    return out;
  }
  return j;
}

}  // namespace

TEST(PlanBenchmark, ShardsMergeToTheSingleProcessResult) {
  // Iteration budgets make our runs deterministic: shards 0 and 1 of 2 together must give the
  // records and the summary of one process.
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadScene(repo + "/scenes/plan/collision_free.yaml", repo);
  plan::PlanBenchmarkOptions o;
  o.planners = {"bi2rrtstar", "rrt_connect"};
  o.runs = 3;
  o.iterations = 100;
  o.seed = 7;
  const nlohmann::json single = plan::runPlanBenchmarkRecords(s, o);
  ASSERT_EQ(single.size(), 6u);
  nlohmann::json merged = nlohmann::json::array();
  for (int shard = 1; shard >= 0; --shard) {  // any order
    plan::PlanBenchmarkOptions so = o;
    so.shard_index = shard;
    so.shard_count = 2;
    int calls = 0;
    so.on_record = [&](const nlohmann::json&) { ++calls; };
    for (const nlohmann::json& r : plan::runPlanBenchmarkRecords(s, so)) {
      EXPECT_EQ(r["run"].get<int>() % 2, shard);
      EXPECT_EQ(r["seed"].get<int>(), 7 + r["run"].get<int>());
      merged.push_back(r);
    }
    EXPECT_EQ(calls, shard == 0 ? 4 : 2);
  }
  const nlohmann::json a = plan::summarizePlanBenchmark(s, o, single);
  const nlohmann::json b = plan::summarizePlanBenchmark(s, o, merged);
  EXPECT_EQ(b["shards"], 2);
  EXPECT_EQ(withoutTimes(a), withoutTimes(b));
  for (const nlohmann::json& p : b["planners"]) {
    EXPECT_EQ(p["runs_done"], 3);
    EXPECT_EQ(p["invalid_paths"], 0);
  }
  // a partial record set (an interrupted benchmark) reports what it has
  const nlohmann::json partial =
      plan::summarizePlanBenchmark(s, o, nlohmann::json::array({single[0], single[1]}));
  EXPECT_EQ(partial["planners"][0]["runs_done"], 1);
  plan::PlanBenchmarkOptions bad = o;
  bad.shard_index = 2;
  bad.shard_count = 2;
  EXPECT_THROW(plan::runPlanBenchmarkRecords(s, bad), std::invalid_argument);
}

TEST(PlanBenchmark, ReportShowsTheFiguresOfTheRecords) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadScene(repo + "/scenes/plan/liquid_transport.yaml", repo);
  plan::PlanBenchmarkOptions o;
  o.planners = {"bi2rrtstar", "bi2rrtstar_faithful"};
  o.runs = 2;
  o.iterations = 300;
  const nlohmann::json records = plan::runPlanBenchmarkRecords(s, o);
  const nlohmann::json summary = plan::summarizePlanBenchmark(s, o, records);
  ASSERT_TRUE(summary.contains("constraint"));
  EXPECT_EQ(summary["constraint"]["coordinates"], nlohmann::json({"roll", "yaw"}));
  // deviation profiles: 51 samples of the constrained coordinates, inside the bounds (the
  // paths passed the validator, whose tolerance is 1e-3); at least one valid path is checked
  int profiles = 0;
  for (const nlohmann::json& r : records) {
    if (!r["valid"].get<bool>()) continue;
    ++profiles;
    const nlohmann::json& d = r["deviation"];
    ASSERT_EQ(d["s"].size(), 51u);
    EXPECT_DOUBLE_EQ(d["s"].front().get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(d["s"].back().get<double>(), 1.0);
    for (const nlohmann::json& row : d["values"])
      for (std::size_t c = 0; c < 2; ++c) {
        EXPECT_GE(row[c].get<double>(), summary["constraint"]["lower"][c].get<double>() - 1e-3);
        EXPECT_LE(row[c].get<double>(), summary["constraint"]["upper"][c].get<double>() + 1e-3);
      }
  }
  EXPECT_GT(profiles, 0) << "no valid path: the profiles were not checked";
  const std::string html = plan::planBenchmarkReportHtml(summary, records);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  std::size_t svgs = 0;
  for (std::size_t p = 0; (p = html.find("<svg", p)) != std::string::npos; ++p) ++svgs;
  EXPECT_EQ(svgs, 3u + 2u);  // Fig. 5.5 rows 2-4, Fig. 5.6 per constrained coordinate
  for (const char* title : {"Success vs desired cost", "Time to reach a cost",
                            "Success vs planning time", "Deviation of roll", "Deviation of yaw"})
    EXPECT_NE(html.find(title), std::string::npos) << title;
  // the summary table shows the records' figures: per planner the number of valid solutions
  // and the median cost over them, counted here from the records
  for (const std::string& name : o.planners) {
    std::vector<double> costs;
    for (const nlohmann::json& r : records)
      if (r["planner"] == name && r["solved"].get<bool>() && r["valid"].get<bool>())
        costs.push_back(r["cost"].get<double>());
    std::sort(costs.begin(), costs.end());
    const std::size_t row = html.find("<tr><td>" + name + "</td>");
    ASSERT_NE(row, std::string::npos) << name;
    const std::string line = html.substr(row + 8, html.find("</tr>", row) - row - 8);
    const std::vector<std::string> cells = split(line, "</td><td>");
    ASSERT_GE(cells.size(), 7u) << line;
    EXPECT_EQ(cells[3], std::to_string(costs.size())) << name;
    if (costs.empty()) {
      EXPECT_EQ(cells[6], "-") << name;
      continue;
    }
    const std::size_t m = costs.size() / 2;
    const double median = costs.size() % 2 ? costs[m] : 0.5 * (costs[m - 1] + costs[m]);
    EXPECT_NEAR(std::stod(cells[6]), median, 5e-4 * median) << name;  // 4 digits shown
  }
}
