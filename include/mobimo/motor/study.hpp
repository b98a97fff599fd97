#pragma once
// Group study of learned joint weights (seed Section 3.5.3): per-trial weight learning, per-joint
// group means and SDs, Welch t-test between the first two groups, one-way ANOVA across all
// groups, optional Pearson correlation of per-subject mean weights with a clinical score, and an
// HTML report with inline SVG figures in the style of the seed's Figs. 3.5 and 3.6.
#include <mobimo/motor/statistics.hpp>
#include <mobimo/motor/weight_learning.hpp>

#include <map>
#include <string>
#include <vector>

namespace mobimo::motor {

/// One learned recording.
struct TrialWeights {
  std::string file;         ///< path
  std::string subject;      ///< file stem up to the first '_' ("P03_T02.mvnx" -> "P03")
  Eigen::VectorXd weights;  ///< dim 19
  double tracking_error_m = 0.0;
  double joint_rmse_rad = 0.0;  ///< the seed's mean residual (WeightLearningResult)
  int iterations = 0;
  double runtime_s = 0.0;        ///< wall time of reading, mapping and learning [s]
  double cpu_s = 0.0;            ///< CPU time of this process over the same span [s]
  WeightLearningResult learned;  ///< everything the learning reported
};

/// Subject id of a recording file: its stem up to the first '_'.
std::string subjectOfFile(const std::string& path);

#ifdef MOBIMO_MOTOR_HAS_MVNX_READER
/// Reads, maps and learns one MVNX file (model scaled from its T-pose).
TrialWeights learnRecordingFile(const std::string& path, Side side,
                                const WeightLearningParams& params = {});
#endif

struct StudyGroup {
  std::string name;
  std::vector<TrialWeights> trials;
};

struct JointStatistics {
  std::string name;
  std::map<std::string, double> mean, sd;  ///< by group name
  TTestResult t_test;  ///< first group vs second group (t = 0, p = 1 with one group)
  AnovaResult anova;   ///< across all groups (F = 0, p = 1 with one group)
  /// Correlation of per-subject mean weight with the clinical score (n = 0 without scores).
  CorrelationResult score_correlation;
};

struct StudyResult {
  std::vector<std::string> groups;
  std::vector<JointStatistics> joints;  ///< dim 19, model order
};

/// Statistics of the learned weights; `scores` maps subject id to clinical score (may be empty).
StudyResult analyzeStudy(const std::vector<StudyGroup>& groups,
                         const std::map<std::string, double>& scores = {});

/// Reads "subject,score" lines (a header line whose score is not a number is skipped); throws
/// std::invalid_argument naming file and line on a malformed line.
std::map<std::string, double> readScores(const std::string& path);

/// Self-contained HTML report: weights per joint per group (mean +- SD bars, Fig. 3.5), t-test
/// per joint (t with significance marks, Fig. 3.6) and a table of every statistic.
std::string studyReportHtml(const StudyResult& result, const std::vector<StudyGroup>& groups);

}  // namespace mobimo::motor
