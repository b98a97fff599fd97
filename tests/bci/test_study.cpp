// The simulated study's user model and menu plumbing with a perfect decoder: every study goal is
// reached in the minimal number of commands that docs/assist.md pins from an independent
// breadth-first search over the menu (S1 3, S2 11, S3 9, S4 14, S5 13 + 12), through the
// knowledge base's menu service, S5's first goal written to the knowledge base.
#include <gtest/gtest.h>

#include <map>

#include "mobimo/bci/study.hpp"

namespace mobimo::bci {
namespace {

DenseNet restNet() {  // any net: the oracle decides the commands
  DenseNet n;
  n.channels = 64;
  n.classes = 5;
  DenseOp op;
  op.in = 64;
  op.out = 5;
  op.kernel = 1;
  op.weight = Eigen::MatrixXf::Zero(5, 64);
  op.bias = Eigen::VectorXf::Zero(5);
  n.branches.push_back({op});
  return n;
}

TEST(Study, PerfectDecoderReachesEveryGoalInTheMinimalCommands) {
  ModelMeta meta;
  meta.channels = electrodeNames();
  const std::map<std::string, int> minimal = {
      {"s1", 3}, {"s2", 11}, {"s3", 9}, {"s4", 14}, {"s5", 25}};
  for (const auto& [goal, steps] : minimal) {
    StudyOptions o;
    o.scene_dir = std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist";
    o.goal = goal;
    o.runs = 1;
    o.oracle = true;
    o.reaction_s = 0.2;
    const StudyResult r = runStudy(restNet(), meta, o);
    ASSERT_EQ(r.runs.size(), 1u);
    EXPECT_TRUE(r.runs[0].reached) << goal;
    EXPECT_EQ(r.runs[0].minimal_steps, steps) << goal;
    EXPECT_EQ(r.runs[0].steps, steps) << goal;
    EXPECT_DOUBLE_EQ(r.runs[0].accuracy(), 1.0);
    EXPECT_DOUBLE_EQ(r.runs[0].pathOptimality(), 1.0);
  }
  StudyOptions bad;
  bad.goal = "s9";
  EXPECT_THROW(runStudy(restNet(), meta, bad), std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::bci
