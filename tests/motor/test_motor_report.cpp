// The motor commands' library side (motor_report.hpp): group specs and folder listing against
// hand-made folders, and a whole study run on a synthetic cohort whose true weight profiles are
// known (the proximal group must weigh the shoulder more than the distributed group).
#include <mobimo/motor/motor_report.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

namespace mobimo::motor {
namespace {

std::string tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mobimo_motor_report_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

TEST(MotorReport, GroupSpecIsNameEqualsFolder) {
  const StudyGroupSpec spec = parseStudyGroupSpec("pd=data/p=1");
  EXPECT_EQ(spec.name, "pd");
  EXPECT_EQ(spec.directory, "data/p=1");  // the first '=' splits
  for (const char* bad : {"pd", "=dir", "pd=", ""})
    EXPECT_THROW(parseStudyGroupSpec(bad), std::invalid_argument) << bad;
}

TEST(MotorReport, StudyRecordingsAreTheSortedMvnxFilesOfAFolder) {
  const std::string dir = tempDir("list");
  for (const char* name : {"b_T1.mvnx", "A_T2.MVNX", "notes.txt", "c.mvnx.bak"})
    std::ofstream(dir + "/" + name) << "x";
  std::filesystem::create_directories(dir + "/d.mvnx");  // a folder is no recording
  EXPECT_EQ(studyRecordings(dir),
            (std::vector<std::string>{dir + "/A_T2.MVNX", dir + "/b_T1.mvnx"}));
  std::filesystem::remove(dir + "/b_T1.mvnx");
  EXPECT_THROW(studyRecordings(dir), std::invalid_argument);  // one file is not a group
  EXPECT_THROW(studyRecordings(dir + "/missing"), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST(MotorReport, JointValuesAreKeyedByTheModelsJointNames) {
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(kUpperBodyDof, 0, kUpperBodyDof - 1);
  const nlohmann::json j = jointValuesJson(v);
  ASSERT_EQ(j.size(), static_cast<std::size_t>(kUpperBodyDof));
  for (int k = 0; k < kUpperBodyDof; ++k)
    EXPECT_EQ(j[upperBodyJointNames()[static_cast<std::size_t>(k)]].get<double>(), k);
}

#ifdef MOBIMO_MOTOR_HAS_MVNX_READER
TEST(MotorReport, StudyRunSeparatesKnownProfiles) {
  const std::string dir = tempDir("study");
  StudyRunOptions options;
  for (WeightProfile profile : {WeightProfile::Proximal, WeightProfile::Distributed}) {
    SyntheticCohortParams params;
    params.profile = profile;
    params.subjects = 3;
    params.trials = 2;
    params.duration_s = 2.0;
    params.frame_rate = 60.0;
    params.seed = 11;
    const std::string name(profileName(profile));
    writeSyntheticCohort(params, dir + "/" + name);
    options.groups.push_back(parseStudyGroupSpec(name + "=" + dir + "/" + name));
  }
  std::ofstream(dir + "/scores.csv") << "subject,score\nproximal-S01,1\nproximal-S02,2\n"
                                        "proximal-S03,3\ndistributed-S01,4\ndistributed-S02,5\n"
                                        "distributed-S03,6\n";
  options.scores_path = dir + "/scores.csv";
  std::vector<std::string> seen;
  options.on_file = [&](const std::string& f) { seen.push_back(f); };
  const StudyRun run = runStudy(options);
  ASSERT_EQ(run.groups.size(), 2u);
  EXPECT_EQ(seen.size(), 12u);  // every file once, group by group
  std::set<std::string> subjects;
  for (const StudyGroup& g : run.groups) {
    ASSERT_EQ(g.trials.size(), 6u);
    for (const TrialWeights& t : g.trials) {
      EXPECT_EQ(t.subject.rfind(g.name + "-S0", 0), 0u) << t.subject;
      subjects.insert(t.subject);
    }
  }
  EXPECT_EQ(subjects.size(), 6u);
  EXPECT_EQ(run.result.groups, (std::vector<std::string>{"proximal", "distributed"}));
  // the true profiles weigh the shoulder pitch more in the proximal group
  const Eigen::VectorXd proximal = profileWeights(WeightProfile::Proximal);
  const Eigen::VectorXd distributed = profileWeights(WeightProfile::Distributed);
  const auto& names = upperBodyJointNames();
  const auto at = std::find(names.begin(), names.end(), "shoulder_pitch") - names.begin();
  ASSERT_GT(proximal[at], distributed[at]);
  const JointStatistics& j = run.result.joints[static_cast<std::size_t>(at)];
  EXPECT_GT(j.mean.at("proximal"), j.mean.at("distributed"));
  EXPECT_EQ(j.score_correlation.n, 6);  // one score per subject
  const nlohmann::json out = toJson(run, "seed", "r.html");
  EXPECT_EQ(out["trials"].size(), 12u);
  EXPECT_EQ(out["joints"].size(), static_cast<std::size_t>(kUpperBodyDof));
  EXPECT_EQ(out["joints"][at]["name"], "shoulder_pitch");
  EXPECT_TRUE(out["joints"][at].contains("score_correlation"));
  EXPECT_EQ(out["trials"][0]["ee_tracking_error_cm"].get<double>(),
            run.groups[0].trials[0].tracking_error_m * 100.0);
  std::filesystem::remove_all(dir);
}
#endif

}  // namespace
}  // namespace mobimo::motor
