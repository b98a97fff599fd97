// The imitation pipeline end to end: the shared recordings (skipped when absent), a synthetic
// one-leg balance, bad input. Every emitted frame must pass the independent stability check.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/imitation_report.hpp>
#include <mobimo/imitation/trajectory_writer.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "one_leg_balance.hpp"

namespace im = mobimo::imitation;
namespace core = mobimo::core;

namespace {

const std::string kSource = MOBIMO_SOURCE_DIR;
const std::string kShared = MOBIMO_SHARED_DIR;

struct Robot {
  core::Model model = core::buildModelFromUrdfFile(kSource + "/models/nao.urdf");
  core::SemanticDescription semantic =
      core::loadSemanticDescriptionFor(kSource + "/models/nao.urdf");
  im::RobotImitationConfig config =
      im::loadRobotImitationConfig(kSource + "/config/robots/nao_imitation.yaml");
};

const Robot& robot() {
  static const Robot r;
  return r;
}

struct ImitationRun {
  std::vector<im::FrameResult> frames;
  im::ImitationSummary summary;
  double rate = 0.0;
};

ImitationRun imitate(const im::MocapRecording& recording, im::ImitationParams params = {}) {
  im::ImitationPipeline pipeline(robot().model, robot().semantic, robot().config, params);
  const im::MocapFrame* fallback = recording.frames.empty() ? nullptr : &recording.frames.front();
  pipeline.start(recording.metadata, fallback);
  ImitationRun run;
  core::Data check_data(robot().model);
  for (const im::MocapFrame& frame : recording.frames) {
    run.frames.push_back(pipeline.process(frame));
    // re-check the emitted configuration from scratch (independent of the pipeline's Data)
    core::forwardKinematics(robot().model, check_data, pipeline.configuration());
    const im::SupportStability s = im::checkSupportStability(
        robot().model, check_data, pipeline.soles(), run.frames.back().robot_support, params);
    EXPECT_TRUE(s.stable) << recording.metadata.source << " frame " << frame.index << " margin "
                          << s.margin_m << " contacts " << s.contacts_ok;
    const Eigen::VectorXd& q = pipeline.configuration();
    EXPECT_TRUE(q.allFinite());
    EXPECT_TRUE(((q - robot().model.lower_limits).array() >= -1e-9).all());
    EXPECT_TRUE(((robot().model.upper_limits - q).array() >= -1e-9).all());
  }
  run.rate = recording.metadata.frame_rate;
  run.summary = im::summarize(run.frames, run.rate);
  return run;
}

void print(const std::string& name, const im::ImitationSummary& s) {
  std::cout << name << ": frames " << s.frames << " rate " << s.rate_hz << " mean " << s.mean_ms
            << " p50 " << s.p50_ms << " p99 " << s.p99_ms << " max " << s.max_ms << " ms (cpu "
            << s.cpu_mean_ms << "/" << s.cpu_p99_ms << "/" << s.cpu_max_ms << "), iters "
            << s.ik_iters_mean << "/" << s.ik_iters_max << ", hand " << s.hand_err_cm
            << " cm, foot " << s.foot_err_cm << " cm, unstable " << s.unstable_frames << ", held "
            << s.held_frames << ", min margin " << s.min_stability_margin_cm
            << " cm, support changes " << s.support_changes << ", single "
            << s.single_support_frames << "\n";
}

std::optional<im::MocapRecording> shared(const std::string& name) {
  const std::string path = kShared + "/data/mocap/" + name;
  if (!std::filesystem::exists(path)) return std::nullopt;
  return im::loadMocapFile(path);
}

using mobimo::imitation::test::oneLegBalance;

}  // namespace

TEST(ImitationPipeline, SharedRecordingsAreStableAndAccurate) {
  int found = 0;
  for (const char* name :
       {"test_mocap.mvnx", "Meri-020.mvnx", "test_mocap.bvh", "cmu_131_01_walk.bvh"}) {
    const std::optional<im::MocapRecording> rec = shared(name);
    if (!rec) continue;
    ++found;
    const ImitationRun run = imitate(*rec);
    print(name, run.summary);
    EXPECT_EQ(run.summary.unstable_frames, 0u) << name;
    EXPECT_LE(run.summary.held_frames, run.summary.frames / 10) << name;
    EXPECT_LT(run.summary.foot_err_cm, 3.0) << name;
    EXPECT_LT(run.summary.hand_err_cm, 3.5) << name;
    EXPECT_EQ(run.summary.frames, rec->frames.size());
  }
  if (found == 0) GTEST_SKIP() << "no shared recordings under " << kShared;
}

// The reachable shell bounds every pose of the robot (seeded random configurations), so the
// distance of a mapped target outside it is a floor of the seed's error: per frame
// unreachable <= error <= reachable_error + unreachable (+ the leg margin the clamp keeps). An
// overestimated inner radius would break the first inequality on frames whose targets lie
// near the shoulder (the sampled shell is exact to ~10 um).
TEST(ImitationPipeline, ReachableShellBoundsPosesAndErrors) {
  const im::ImitationPipeline pipeline(robot().model, robot().semantic, robot().config);
  const core::Model& model = robot().model;
  core::Data data(model);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    Eigen::VectorXd q(model.nq);
    for (int i = 0; i < model.nq; ++i)
      q[i] = model.lower_limits[i] + (model.upper_limits[i] - model.lower_limits[i]) * unit(rng);
    core::forwardKinematics(model, data, q);
    for (size_t l = 0; l < im::kLimbCount; ++l) {
      const im::LimbConfig& limb = robot().config.limbs[l];
      if (!limb.locked.empty() && im::isLeg(static_cast<im::Limb>(l)))
        q[model.variableIndex(limb.locked.front())] = 0.0;  // the chain's locked joint
    }
    core::forwardKinematics(model, data, q);
    for (size_t l = 0; l < im::kLimbCount; ++l) {
      const im::LimbConfig& limb = robot().config.limbs[l];
      const double r = (core::framePose(model, data, model.frameIndex(limb.tip)).translation -
                        core::framePose(model, data, model.frameIndex(limb.base)).translation)
                           .norm();
      EXPECT_GE(r, pipeline.minimumReach()[l] - 1e-6) << limb.tip;
      EXPECT_LE(r, pipeline.maximumReach()[l] + 1e-6) << limb.tip;
    }
  }
  int found = 0;
  for (const char* name : {"test_mocap.mvnx", "test_mocap.bvh", "cmu_131_01_walk.bvh"}) {
    const std::optional<im::MocapRecording> rec = shared(name);
    if (!rec) continue;
    ++found;
    for (const im::ImitationParams& params :
         {im::ImitationParams{}, im::ImitationParams::faithful()}) {
      const ImitationRun run = imitate(*rec, params);
      for (const im::FrameResult& f : run.frames)
        for (size_t l = 0; l < im::kLimbCount; ++l) {
          EXPECT_GE(f.error[l], f.unreachable[l] - 2e-5) << name << " frame " << f.index;
          const double margin = im::isLeg(static_cast<im::Limb>(l)) ? params.leg_reach_margin : 0;
          EXPECT_LE(f.error[l], f.reachable_error[l] + f.unreachable[l] + margin + 1e-9) << name;
        }
    }
  }
  if (found == 0) GTEST_SKIP() << "no shared recordings under " << kShared;
}

// The improvements against the seed's variant on the shared recordings: the arms' LM finish
// reaches the reachable targets where 30 DLS iterations stop short; keeping the leg height in
// double support (experimental, off by default) lets fewer frames of the CMU walk fail the
// independent check.
TEST(ImitationPipeline, ImprovementsReduceErrorsAndHeldFrames) {
  const std::optional<im::MocapRecording> mvnx = shared("test_mocap.mvnx");
  const std::optional<im::MocapRecording> walk = shared("cmu_131_01_walk.bvh");
  if (!mvnx || !walk) GTEST_SKIP() << "shared recordings not available";
  const ImitationRun improved = imitate(*mvnx);
  const ImitationRun seed = imitate(*mvnx, im::ImitationParams::faithful());
  print("test_mocap.mvnx improved", improved.summary);
  print("test_mocap.mvnx seed", seed.summary);
  EXPECT_LT(improved.summary.hand_err_cm, seed.summary.hand_err_cm);
  EXPECT_LT(improved.summary.hand_err_reachable_cm, 0.1);
  EXPECT_GT(seed.summary.hand_err_reachable_cm, 0.1);
  im::ImitationParams keeping;
  keeping.keep_leg_height = true;
  const ImitationRun kept = imitate(*walk, keeping);
  const ImitationRun crouched = imitate(*walk);
  print("cmu walk with keep_leg_height", kept.summary);
  print("cmu walk", crouched.summary);
  EXPECT_EQ(kept.summary.unstable_frames, 0u);
  EXPECT_LT(kept.summary.held_frames, crouched.summary.held_frames);
}

TEST(ImitationPipeline, OneLegBalanceEntersAndLeavesSingleSupport) {
  const im::MocapRecording rec = oneLegBalance();
  const ImitationRun run = imitate(rec);
  print("one-leg", run.summary);
  EXPECT_EQ(run.summary.unstable_frames, 0u);
  EXPECT_EQ(run.summary.held_frames, 0u);
  // the robot balances on the left foot for most of the human's single-support phase
  EXPECT_GE(run.summary.single_support_frames, 70u);
  EXPECT_EQ(run.summary.support_changes, 2u);
  size_t left_frames = 0;
  for (const im::FrameResult& f : run.frames) {
    EXPECT_NE(f.robot_support, im::SupportMode::Right);
    if (f.robot_support == im::SupportMode::Left) {
      ++left_frames;
      // single support only while the human is in it, or while the swing foot touches down
      EXPECT_TRUE(f.human_support == im::SupportMode::Left || left_frames > 60)
          << "frame " << f.index;
      EXPECT_EQ(f.robot_offset, 0.0);
    }
  }
  EXPECT_EQ(left_frames, run.summary.single_support_frames);
  EXPECT_LT(run.summary.hand_err_cm, 1.4);
  EXPECT_LT(run.summary.foot_err_cm, 1.6);
}

TEST(ImitationPipeline, ReferencePostureMapsToRobotReference) {
  im::MocapRecording rec = oneLegBalance(10);
  rec.frames.assign(5, rec.metadata.calibration.front());
  for (size_t i = 0; i < rec.frames.size(); ++i) rec.frames[i].index = static_cast<int64_t>(i);
  im::ImitationPipeline pipeline(robot().model, robot().semantic, robot().config);
  pipeline.start(rec.metadata);
  for (const auto& f : rec.frames) pipeline.process(f);
  // the mapped targets are the robot's T-pose tips, reached to within millimetres
  core::Data data(robot().model);
  core::forwardKinematics(robot().model, data, pipeline.referenceConfiguration());
  for (size_t l = 0; l < 2; ++l) {
    const core::Transform tip =
        core::framePose(robot().model, data, robot().model.frameIndex(robot().config.limbs[l].tip));
    EXPECT_LT((tip.translation - pipeline.mappedTargets()[l]).norm(), 1e-9);
  }
  const Eigen::VectorXd& q = pipeline.configuration();
  const Eigen::VectorXd& ref = pipeline.referenceConfiguration();
  for (const char* joint : {"LShoulderPitch", "LShoulderRoll", "RShoulderPitch", "RShoulderRoll"})
    EXPECT_NEAR(q[robot().model.variableIndex(joint)], ref[robot().model.variableIndex(joint)],
                0.02)
        << joint;
}

TEST(ImitationPipeline, NanFrameIsAClearErrorAndLeavesTheStateAlone) {
  im::MocapRecording rec = oneLegBalance(10);
  im::ImitationPipeline pipeline(robot().model, robot().semantic, robot().config);
  pipeline.start(rec.metadata);
  pipeline.process(rec.frames[0]);
  const Eigen::VectorXd before = pipeline.configuration();
  im::MocapFrame bad = rec.frames[1];
  bad.index = 17;
  bad.segments[static_cast<size_t>(*rec.metadata.segmentIndex("LeftHand"))].position.x() =
      std::numeric_limits<double>::quiet_NaN();
  try {
    pipeline.process(bad);
    FAIL() << "expected ImitationError";
  } catch (const im::ImitationError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 17"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("left_hand"), std::string::npos) << e.what();
  }
  EXPECT_EQ(pipeline.configuration(), before);
  im::MocapFrame short_frame = rec.frames[1];
  short_frame.segments.resize(3);
  EXPECT_THROW(pipeline.process(short_frame), im::ImitationError);
  im::MocapFrame nan_com = rec.frames[1];
  nan_com.center_of_mass = Eigen::Vector3d::Constant(std::nan(""));
  EXPECT_THROW(pipeline.process(nan_com), im::ImitationError);
  EXPECT_NO_THROW(pipeline.process(rec.frames[1]));
}

TEST(ImitationPipeline, MissingReferenceAndBodyPartsAreClearErrors) {
  im::MocapRecording rec = oneLegBalance(10);
  im::ImitationPipeline pipeline(robot().model, robot().semantic, robot().config);
  im::MocapMetadata no_tpose = rec.metadata;
  no_tpose.calibration.clear();
  EXPECT_THROW(pipeline.start(no_tpose), im::ImitationError);
  EXPECT_NO_THROW(pipeline.start(no_tpose, &rec.frames[0]));
  im::MocapMetadata no_hand = rec.metadata;
  no_hand.body_parts[static_cast<size_t>(im::BodyPart::LeftHand)] = -1;
  try {
    pipeline.start(no_hand);
    FAIL() << "expected ImitationError";
  } catch (const im::ImitationError& e) {
    EXPECT_NE(std::string(e.what()).find("left_hand"), std::string::npos) << e.what();
  }
  EXPECT_THROW(pipeline.process(rec.frames[0]), im::ImitationError);  // not started
}

TEST(ImitationPipeline, ConfigErrorsNameTheInput) {
  im::RobotImitationConfig config = robot().config;
  config.limbs[0].tip = "no_such_link";
  try {
    im::ImitationPipeline p(robot().model, robot().semantic, config);
    FAIL();
  } catch (const im::ImitationError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_link"), std::string::npos);
  }
  config = robot().config;
  config.limbs[3].locked.clear();  // RHipYawPitch (mimic of LHipYawPitch) on both legs
  config.limbs[2].locked.clear();
  EXPECT_THROW(im::ImitationPipeline(robot().model, robot().semantic, config), im::ImitationError);
  EXPECT_THROW(im::parseRobotImitationConfig("robot: x\nleft_arm:\n  root: torso\n", "bad.yaml"),
               im::ImitationError);
  try {
    im::parseRobotImitationConfig("robot: x\n\tleft_arm: 1\n", "tabs.yaml");
    FAIL();
  } catch (const im::ImitationError& e) {
    EXPECT_NE(std::string(e.what()).find("tabs.yaml:2"), std::string::npos) << e.what();
  }
}

TEST(ImitationPipeline, TrajectoryCsvJsonAndReport) {
  const im::MocapRecording rec = oneLegBalance(20);
  im::ImitationPipeline pipeline(robot().model, robot().semantic, robot().config);
  pipeline.start(rec.metadata);
  const std::string dir = ::testing::TempDir();
  std::vector<im::FrameResult> frames;
  {
    im::TrajectoryWriter csv(dir + "/traj.csv", robot().model);
    im::TrajectoryWriter json(dir + "/traj.json", robot().model);
    for (const auto& f : rec.frames) {
      frames.push_back(pipeline.process(f));
      csv.write(f.time, pipeline.configuration());
      json.write(f.time, pipeline.configuration());
    }
  }
  std::ifstream in(dir + "/traj.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("time,HeadYaw,HeadPitch,LHipYawPitch", 0), 0u) << header;
  EXPECT_NE(header.find("RHipYawPitch"), std::string::npos);
  size_t rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, rec.frames.size());
  std::ifstream json_in(dir + "/traj.json");
  std::stringstream text;
  text << json_in.rdbuf();
  EXPECT_NE(text.str().find("\"frames\""), std::string::npos);
  EXPECT_NE(text.str().rfind("]}"), std::string::npos);
  const std::string html =
      im::imitationReportHtml("synthetic", frames, im::summarize(frames, 30.0));
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("Fig. 2.11"), std::string::npos);
  EXPECT_THROW(im::TrajectoryWriter(dir + "/traj.txt", robot().model), im::ImitationError);
  EXPECT_THROW(im::TrajectoryStreamer("tcp://1.2.3.4:5", robot().model), im::ImitationError);
}
