// The imitation pipeline end to end: the shared recordings (skipped when absent), a synthetic
// one-leg balance, bad input. Every emitted frame must pass the pipeline's stability check and a
// separately written one (independent_stability.hpp: KDL poses, urdfdom masses, brute-force hull).
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/core/stability.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/imitation_report.hpp>
#include <mobimo/imitation/trajectory_writer.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <span>
#include <sstream>

#include "independent_stability.hpp"
#include "nao_test_robot.hpp"
#include "one_leg_balance.hpp"

namespace im = mobimo::imitation;
namespace core = mobimo::core;

namespace {

const std::string kShared = MOBIMO_SHARED_DIR;

using Robot = im::test::NaoTestRobot;
const Robot& robot() {
  return im::test::naoTestRobot();
}

struct ImitationRun {
  std::vector<im::FrameResult> frames;
  im::ImitationSummary summary;
  double rate = 0.0;
};

im::test::IndependentStability& independentStability() {
  static im::test::IndependentStability check(std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf",
                                              robot().model, robot().semantic.soles);
  return check;
}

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
    // and by the separately written check (KDL poses, urdfdom masses, brute-force hull)
    const im::SupportMode support = run.frames.back().robot_support;
    const im::test::IndependentVerdict v =
        independentStability().check(pipeline.configuration(), support != im::SupportMode::Right,
                                     support != im::SupportMode::Left);
    EXPECT_GE(v.margin_m, params.stability_margin - 1e-9)
        << recording.metadata.source << " frame " << frame.index;
    if (s.margin_m > 0 && v.margin_m > 0) {
      EXPECT_NEAR(v.margin_m, s.margin_m, 1e-9);
    }
    if (support == im::SupportMode::Double) {
      EXPECT_LE(v.sole_height_gap_m, params.contact_height_tolerance + 1e-9) << frame.index;
      EXPECT_LE(v.sole_tilt_rad, params.contact_tilt_tolerance + 1e-9) << frame.index;
    } else {
      EXPECT_GE(v.swing_clearance_m, -params.contact_height_tolerance - 1e-9) << frame.index;
    }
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
  return im::test::sharedRecording(name);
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
    const bool walk = std::string(name) == "cmu_131_01_walk.bvh";
    // default (dynamic_stepping): the pelvis shift moves the planted feet against the trunk,
    // and on the walk they stay planted while the human's walk (feet <= 1.6 cm is the issue's
    // goal); frame by frame: the CMU walk's mapped feet cross (FeetNeverCross), its feet stay
    // ~4 cm off them
    const ImitationRun run = imitate(*rec);
    const ImitationRun frame_by_frame = imitate(*rec, im::ImitationParams::frameByFrame());
    print(name, run.summary);
    print(std::string(name) + " frame by frame", frame_by_frame.summary);
    for (const ImitationRun* r : {&run, &frame_by_frame}) {
      EXPECT_EQ(r->summary.unstable_frames, 0u) << name;
      // no frame is replaced by the last stable one (docs/imitation.md's table: 0 on every
      // shared recording in both variants; the seed variant holds 163 on the CMU walk)
      EXPECT_EQ(r->summary.held_frames, 0u) << name;
      EXPECT_LT(r->summary.hand_err_cm, 3.5) << name;
      EXPECT_EQ(r->summary.frames, rec->frames.size());
    }
    EXPECT_LT(run.summary.foot_err_cm, walk ? 10.0 : 1.6) << name;
    // the walk frame by frame: 4.70 cm without the joint speed limit, 5.30 with it (the legs'
    // steps slowed in 260 frames; docs/imitation.md, "Executable output")
    EXPECT_LT(frame_by_frame.summary.foot_err_cm, walk ? 5.5 : 0.5) << name;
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
// reaches the reachable targets where 30 DLS iterations stop short; on the CMU walk (a deep
// crouch at frames 330-450 where the human's feet come closer to the hips than flat NAO feet
// can) no frame is held, and it is the retry from the last stable legs that removes them.
TEST(ImitationPipeline, ImprovementsReduceErrorsAndHeldFrames) {
  const std::optional<im::MocapRecording> mvnx = shared("test_mocap.mvnx");
  const std::optional<im::MocapRecording> walk = shared("cmu_131_01_walk.bvh");
  if (!mvnx || !walk) GTEST_SKIP() << "shared recordings not available";
  // the frame-by-frame improvements against the seed's variant (dynamic_stepping: elsewhere)
  // without the joint speed limit: these mechanisms were measured before it (with it and the feet
  // separated along their difference 36 frames are held: docs/imitation.md, known weakness)
  const im::ImitationParams base =
      im::ImitationParams::withoutJointSpeedLimit(im::ImitationParams::frameByFrame());
  const ImitationRun improved = imitate(*mvnx, base);
  const ImitationRun seed = imitate(*mvnx, im::ImitationParams::faithful());
  print("test_mocap.mvnx improved", improved.summary);
  print("test_mocap.mvnx seed", seed.summary);
  EXPECT_LT(improved.summary.hand_err_cm, seed.summary.hand_err_cm);
  EXPECT_LT(improved.summary.hand_err_reachable_cm, 0.1);
  EXPECT_GT(seed.summary.hand_err_reachable_cm, 0.1);
  const ImitationRun walked = imitate(*walk, base);
  const ImitationRun walked_seed = imitate(*walk, im::ImitationParams::faithful());
  // without the lateral foot separation the mapped feet cross (see FeetNeverCross), legs end at
  // hip-roll and knee limits and frames fail the check; the retry from the last stable legs
  // then keeps every frame
  im::ImitationParams crossing = base;
  crossing.separate_feet_laterally = false;
  im::ImitationParams crossing_no_retry = crossing;
  crossing_no_retry.retry_unstable = false;
  const ImitationRun walked_crossing = imitate(*walk, crossing);
  const ImitationRun walked_no_retry = imitate(*walk, crossing_no_retry);
  print("cmu walk improved", walked.summary);
  print("cmu walk seed", walked_seed.summary);
  print("cmu walk, feet separated along their difference", walked_crossing.summary);
  print("cmu walk, ... and without retry", walked_no_retry.summary);
  EXPECT_EQ(walked.summary.unstable_frames, 0u);
  EXPECT_EQ(walked.summary.held_frames, 0u);
  EXPECT_EQ(walked_crossing.summary.held_frames, 0u);
  EXPECT_GT(walked_crossing.summary.retried_frames, 0u);
  EXPECT_GT(walked_seed.summary.held_frames, 100u);
  EXPECT_GT(walked_no_retry.summary.held_frames, 5u);
  // the seed's foot error is against targets whose feet cross: only without the separation,
  // which moves the robot's feet off them, is it far below the seed variant's
  EXPECT_LT(walked_crossing.summary.foot_err_cm, walked_seed.summary.foot_err_cm - 2.0);
  EXPECT_LT(walked.summary.foot_err_cm, walked_seed.summary.foot_err_cm);
  EXPECT_LT(walked.summary.hand_err_cm, walked_seed.summary.hand_err_cm - 1.0);
  for (const im::FrameResult& f : walked.frames) {
    EXPECT_FALSE(f.held) << "frame " << f.index;
    EXPECT_TRUE(f.retries > 0 || !f.legs_held);
  }
  // the early single-support entry lets the robot step (the seed's variant waits for offset 0
  // or 1 and steps in 3 frames of the walk's 994)
  im::ImitationParams late = base;
  late.early_single_support = false;
  const ImitationRun walked_late = imitate(*walk, late);
  print("cmu walk without the early single support", walked_late.summary);
  EXPECT_GT(walked.summary.single_support_frames, 50u);
  EXPECT_LT(walked_late.summary.single_support_frames, 20u);
  EXPECT_EQ(walked_late.summary.held_frames, 0u);
}

// separate_feet_laterally: the CMU rest pose splays the legs, so the walk's mapped feet cross
// (the left sole right of the right one); the robot's soles (FK of the emitted frames, trunk
// frame) then stay apart laterally on every frame, where pushing along the feet's difference
// leaves them crossed for hundreds of frames. FrameResult::foot_crossing bounds the feet's mean
// error from below on every frame whose soles do not overlap side by side.
TEST(ImitationPipeline, FeetNeverCross) {
  const std::optional<im::MocapRecording> walk = shared("cmu_131_01_walk.bvh");
  if (!walk) GTEST_SKIP() << "shared recording not available";
  const core::Model& model = robot().model;
  core::Data data(model);
  const int torso = model.frameIndex("torso");
  const im::ImitationPipeline probe(model, robot().semantic, robot().config);
  const std::array<core::Sole, 2>& soles = probe.soles();
  const double sole_width =
      0.5 * (soles[0].max_y - soles[0].min_y + soles[1].max_y - soles[1].min_y);
  int floor_frames = 0;
  const auto gaps = [&](const im::ImitationParams& params, int& crossed, int& mapped_crossed) {
    im::ImitationPipeline pipeline(model, robot().semantic, robot().config, params);
    pipeline.start(walk->metadata);
    double smallest = 1.0;
    constexpr auto kLL = static_cast<size_t>(im::Limb::LeftLeg);
    constexpr auto kRL = static_cast<size_t>(im::Limb::RightLeg);
    for (const im::MocapFrame& frame : walk->frames) {
      const im::FrameResult& r = pipeline.process(frame);
      core::forwardKinematics(model, data, pipeline.configuration());
      const core::Transform to_trunk = core::framePose(model, data, torso).inverse();
      const double gap =
          (to_trunk * core::framePose(model, data, pipeline.soles()[0].frame)).translation.y() -
          (to_trunk * core::framePose(model, data, pipeline.soles()[1].frame)).translation.y();
      smallest = std::min(smallest, gap);
      // foot_crossing is a floor of the feet's mean error whenever the soles do not overlap
      // side by side (triangle inequality on the lateral components)
      if (gap >= sole_width) {
        ++floor_frames;
        EXPECT_GE(0.5 * (r.error[kLL] + r.error[kRL]), r.foot_crossing - 1e-9) << r.index;
      }
      if (gap < 0.0) ++crossed;
      if (pipeline.mappedTargets()[kLL].y() < pipeline.mappedTargets()[kRL].y()) ++mapped_crossed;
    }
    return smallest;
  };
  int crossed = 0, mapped_crossed = 0, crossed_old = 0, mapped_crossed_old = 0;
  int crossed_default = 0, mapped_crossed_default = 0;
  const double smallest = gaps(im::ImitationParams::frameByFrame(), crossed, mapped_crossed);
  im::ImitationParams old_rule = im::ImitationParams::frameByFrame();
  old_rule.separate_feet_laterally = false;
  gaps(old_rule, crossed_old, mapped_crossed_old);
  // dynamic_stepping (default): planted feet, from the separated stance on
  const double smallest_default =
      gaps(im::ImitationParams{}, crossed_default, mapped_crossed_default);
  EXPECT_EQ(crossed_default, 0);
  EXPECT_GT(smallest_default, 0.05);
  std::cout << "smallest lateral sole gap " << smallest << " m; crossed frames " << crossed
            << " (mapped " << mapped_crossed << "), along the difference " << crossed_old << "\n";
  EXPECT_GT(mapped_crossed, 100);  // the input does cross them
  EXPECT_EQ(crossed, 0);
  EXPECT_GT(smallest, 0.05);  // NAO soles 5.3 cm wide (FSR), centres 10 cm apart at the hips
  EXPECT_GT(crossed_old, 100);
  EXPECT_GT(floor_frames, 900);  // (all runs)
}

// hand_limit_in_single_support_only: on test_mocap.bvh (no single support; the second frame
// drops the arms from the T-pose) the hands then reach their reachable targets to 0.1 cm, so the
// seed's error is at its floor (the mapped targets inside the arm's shortest reach, 13.77 cm:
// also from the facts table's elbow geometry, docs/imitation.md); the old rule also limits
// them while the robot's offset lags the human's and leaves 0.2 cm.
TEST(ImitationPipeline, HandsReachTheirFloorWithoutTheDoubleSupportSpeedLimit) {
  const std::optional<im::MocapRecording> bvh = shared("test_mocap.bvh");
  if (!bvh) GTEST_SKIP() << "shared recording not available";
  // the post-processing rule alone: without the joint speed limit, which makes the hands lag
  // the T-pose -> arms-down jump of the second frame whatever the rule
  im::ImitationParams old_rule = im::ImitationParams::withoutJointSpeedLimit();
  old_rule.hand_limit_in_single_support_only = false;
  const ImitationRun improved = imitate(*bvh, im::ImitationParams::withoutJointSpeedLimit());
  const ImitationRun limited = imitate(*bvh, old_rule);
  print("test_mocap.bvh", improved.summary);
  print("test_mocap.bvh, hand limit while the offset lags", limited.summary);
  EXPECT_LT(improved.summary.hand_err_reachable_cm, 0.1);
  EXPECT_LT(improved.summary.hand_err_cm, improved.summary.hand_unreachable_cm + 0.1);
  EXPECT_GT(limited.summary.hand_err_reachable_cm, 0.15);
  EXPECT_GE(improved.summary.hand_err_cm, improved.summary.hand_unreachable_cm);
}

// keep_leg_height on the one-leg balance (touch-down at the foot speed limit, the harder case):
// between two double-support frames the feet's mean height along the ground normal (FK of the
// emitted configurations, trunk frame) stays put for leg_height_settle_time after the
// touch-down and otherwise changes at most at leg_height_speed (plus 0.5 mm per frame), also
// from the touch-down into double support; the unlimited levelling (1 m/s, no settling) bends
// both knees in the first double-support frames (the MuJoCo replay then falls). (On the CMU walk
// the legs' reach limit overrides the rate at the ends of a stride, where a foot may only come
// closer.)
TEST(ImitationPipeline, LegLevellingLimitsTheTrunkHeightSpeed) {
  const im::MocapRecording rec = oneLegBalance();
  const core::Model& model = robot().model;
  core::Data data(model);
  const int torso = model.frameIndex("torso");
  const double dt = 1.0 / rec.metadata.frame_rate;
  int settling = 0;
  const auto fastest = [&](const im::ImitationParams& params, int& compared) {
    im::ImitationPipeline pipeline(model, robot().semantic, robot().config, params);
    pipeline.start(rec.metadata);
    double worst = 0.0, previous = 0.0, since_touchdown = 1e9;
    bool has_previous = false;
    for (const im::MocapFrame& frame : rec.frames) {
      const im::FrameResult& r = pipeline.process(frame);
      since_touchdown = r.robot_support == im::SupportMode::Double ? since_touchdown + dt : 0.0;
      core::forwardKinematics(model, data, pipeline.configuration());
      const core::Transform to_trunk = core::framePose(model, data, torso).inverse();
      const core::Transform left =
          to_trunk * core::framePose(model, data, pipeline.soles()[0].frame);
      const core::Transform right =
          to_trunk * core::framePose(model, data, pipeline.soles()[1].frame);
      const Eigen::Vector3d n = (left.rotation.col(2) + right.rotation.col(2)).normalized();
      const double height = 0.5 * (left.translation + right.translation).dot(n);
      const bool is_double = r.robot_support == im::SupportMode::Double && r.retries == 0;
      if (is_double && has_previous) {
        worst = std::max(worst, std::abs(height - previous) / dt);
        ++compared;
        // held just after the touch-down (the landed foot may still rebound); not in the first
        // double-support frame, where the landed leg is stretched and the reach limit may only
        // shorten it (1.5 mm here)
        if (since_touchdown > 1.5 * dt && since_touchdown < params.leg_height_settle_time &&
            params.keep_leg_height) {
          EXPECT_LT(std::abs(height - previous), 5e-4) << "frame " << frame.index;
          ++settling;
        }
      }
      previous = height;
      has_previous = true;
    }
    return worst;
  };
  int compared = 0, compared_unlimited = 0;
  // frame by frame (the lean of Eq. 2.12 moves the feet against the trunk; dynamic_stepping's
  // pelvis shift does too, by design)
  // without the joint speed limit: a frame whose legs it slowed is followed by one that catches
  // up faster than leg_height_speed (0.77 mm instead of 0.5 at frame 153; known weakness)
  im::ImitationParams levelled =
      im::ImitationParams::withoutJointSpeedLimit(im::ImitationParams::frameByFrame());
  levelled.gentle_touchdown = false;  // touch-down at the foot speed limit: the larger step
  const double speed = fastest(levelled, compared);
  im::ImitationParams unlimited = levelled;
  unlimited.leg_height_speed = 1.0;
  unlimited.leg_height_settle_time = 0.0;
  const double speed_unlimited = fastest(unlimited, compared_unlimited);
  std::cout << "fastest trunk height change in double support " << speed << " m/s, unlimited "
            << speed_unlimited << " m/s\n";
  EXPECT_GT(compared, 60);
  // 0.5 mm per frame: the foot IK tolerance and the normal turning between frames
  const double bound = levelled.leg_height_speed + 5e-4 / dt;
  EXPECT_LE(speed, bound);
  EXPECT_GT(speed_unlimited, 1.5 * bound);
  EXPECT_GE(settling, 7);  // 0.3 s at 30 Hz after the one touch-down
}

// follow_missing_foot: with the gentle touch-down (and no levelling) the first double-support
// frames after the one-leg balance have a foot that cannot reach its retargeted sole; the old
// rule moved the wrong foot and 19 frames failed the check (held); following the foot that
// missed leaves none.
TEST(ImitationPipeline, TheFootThatMissedSetsTheSupportPlane) {
  // frame by frame, without the levelling, which also avoids these misses
  im::ImitationParams followed_rule = im::ImitationParams::frameByFrame();
  followed_rule.keep_leg_height = false;
  followed_rule.retry_unstable = false;
  im::ImitationParams old_rule = followed_rule;
  old_rule.follow_missing_foot = false;
  const ImitationRun followed = imitate(oneLegBalance(), followed_rule);
  const ImitationRun not_followed = imitate(oneLegBalance(), old_rule);
  print("one-leg, follow the missing foot", followed.summary);
  print("one-leg, old rule", not_followed.summary);
  EXPECT_EQ(followed.summary.held_frames, 0u);
  EXPECT_EQ(followed.summary.retried_frames, 0u);
  EXPECT_GT(not_followed.summary.held_frames, 5u);
}

TEST(ImitationPipeline, OneLegBalanceEntersAndLeavesSingleSupport) {
  const im::MocapRecording rec = oneLegBalance();
  // default (dynamic_stepping): lift-off once the CoM and its capture point are over the stance
  // sole; the pelvis shift that brings the CoM there moves the planted feet against the trunk,
  // so the feet are ~4 cm off the mapped targets (frame by frame: < 1.6 cm, with the lean)
  const ImitationRun dynamic = imitate(rec);
  print("one-leg (dynamic stepping)", dynamic.summary);
  EXPECT_EQ(dynamic.summary.unstable_frames, 0u);
  EXPECT_EQ(dynamic.summary.held_frames, 0u);
  EXPECT_GE(dynamic.summary.single_support_frames, 70u);
  EXPECT_EQ(dynamic.summary.support_changes, 2u);
  EXPECT_LT(dynamic.summary.hand_err_cm, 1.4);
  EXPECT_LT(dynamic.summary.foot_err_cm, 5.0);
  const im::ImitationParams params = im::ImitationParams::frameByFrame();
  const ImitationRun run = imitate(rec, params);
  print("one-leg", run.summary);
  EXPECT_EQ(run.summary.unstable_frames, 0u);
  EXPECT_EQ(run.summary.held_frames, 0u);
  // the robot balances on the left foot for most of the human's single-support phase
  EXPECT_GE(run.summary.single_support_frames, 70u);
  EXPECT_EQ(run.summary.support_changes, 2u);
  size_t left_frames = 0;
  double previous_offset = 1.0;
  for (const im::FrameResult& f : run.frames) {
    EXPECT_NE(f.robot_support, im::SupportMode::Right);
    if (f.robot_support == im::SupportMode::Left) {
      ++left_frames;
      // single support only while the human is in it, or while the swing foot touches down
      EXPECT_TRUE(f.human_support == im::SupportMode::Left || left_frames > 60)
          << "frame " << f.index;
      // entered within the entry offset of the left foot, then on towards it
      EXPECT_LE(f.robot_offset, params.single_support_entry_offset);
      EXPECT_LE(f.robot_offset, previous_offset);
    }
    previous_offset = f.robot_offset;
  }
  // the seed's variant enters only at offset 0 exactly
  for (const im::FrameResult& f : imitate(rec, im::ImitationParams::faithful()).frames)
    if (f.robot_support == im::SupportMode::Left) {
      EXPECT_EQ(f.robot_offset, 0.0);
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

namespace {
// Largest angle [deg] between the trunk's z axis and the mean sole normal of the support soles,
// and largest change [m] of the in-plane sole difference between consecutive double-support
// frames, from FK of the emitted configurations (independent of the pipeline's bookkeeping).
struct TrunkTilt {
  double max_tilt_deg = 0.0, max_slide_m = 0.0;
  double total_slide_m = 0.0;  ///< summed over consecutive double-support frames
  int slides_above_1mm = 0;
  im::ImitationSummary summary;
};
TrunkTilt trunkTilt(const im::MocapRecording& recording, const im::ImitationParams& params) {
  const core::Model& model = robot().model;
  im::ImitationPipeline pipeline(model, robot().semantic, robot().config, params);
  pipeline.start(recording.metadata, &recording.frames.front());
  core::Data data(model);
  const int torso = model.frameIndex("torso");
  TrunkTilt out;
  std::vector<im::FrameResult> frames;
  Eigen::Vector3d last_difference = Eigen::Vector3d::Zero();
  bool planted = false;
  for (const im::MocapFrame& frame : recording.frames) {
    const im::FrameResult& r = pipeline.process(frame);
    frames.push_back(r);
    core::forwardKinematics(model, data, pipeline.configuration());
    const core::Transform left = core::framePose(model, data, pipeline.soles()[0].frame);
    const core::Transform right = core::framePose(model, data, pipeline.soles()[1].frame);
    const Eigen::Vector3d n =
        r.robot_support == im::SupportMode::Double
            ? Eigen::Vector3d((left.rotation.col(2) + right.rotation.col(2)).normalized())
            : Eigen::Vector3d(
                  (r.robot_support == im::SupportMode::Left ? left : right).rotation.col(2));
    const Eigen::Vector3d z = core::framePose(model, data, torso).rotation.col(2);
    out.max_tilt_deg =
        std::max(out.max_tilt_deg, std::acos(std::clamp(z.dot(n), -1.0, 1.0)) * 180.0 / M_PI);
    if (r.robot_support == im::SupportMode::Double) {
      Eigen::Vector3d d = right.translation - left.translation;
      d -= d.dot(n) * n;
      if (planted) {
        const double slide = (d - last_difference).norm();
        out.max_slide_m = std::max(out.max_slide_m, slide);
        out.total_slide_m += slide;
        out.slides_above_1mm += slide > 1e-3 ? 1 : 0;
      }
      last_difference = d;
      planted = true;
    } else {
      planted = false;
    }
  }
  out.summary = im::summarize(frames, recording.metadata.frame_rate);
  return out;
}
}  // namespace

// upright_trunk (experimental, off by default) with trunk_tilt_speed 0: the trunk stays upright
// over the support soles and planted feet do not slide against each other in double support;
// every frame stays stable.
// The default (Eq. 2.12) tilts the trunk over the stride and moves a foot towards the CoM.
TEST(ImitationPipeline, UprightTrunkKeepsTheTrunkLevelAndTheFeetPlanted) {
  const std::optional<im::MocapRecording> walk = shared("cmu_131_01_walk.bvh");
  if (!walk) GTEST_SKIP() << "shared recording not available";
  im::ImitationParams upright = im::ImitationParams::frameByFrame();
  upright.upright_trunk = true;
  upright.trunk_tilt_speed = 0.0;  // vertical throughout (the default 0.5 rad/s leans in single
                                   // support)
  const TrunkTilt level = trunkTilt(*walk, upright);
  const TrunkTilt seed_rule = trunkTilt(*walk, im::ImitationParams::frameByFrame());
  print("cmu walk, upright trunk", level.summary);
  for (const auto& [name, t] : {std::pair{"upright", &level}, std::pair{"default", &seed_rule}})
    std::cout << name << ": trunk tilt over the soles at most " << t->max_tilt_deg
              << " deg; feet sliding against each other in double support: at most "
              << 1e3 * t->max_slide_m << " mm per frame, " << 1e2 * t->total_slide_m
              << " cm in all, " << t->slides_above_1mm << " frames above 1 mm\n";
  EXPECT_EQ(level.summary.unstable_frames, 0u);
  EXPECT_LT(level.max_tilt_deg, 1.0);
  EXPECT_GT(seed_rule.max_tilt_deg, 10.0);
  EXPECT_LT(level.max_slide_m, 0.005);  // a foot at its reach limit
  EXPECT_GT(seed_rule.max_slide_m, 0.005);
}

// limit_offset_acceleration (experimental): the robot offset's velocity changes by at most
// offset_acceleration * dt per frame (the velocity limit alone reverses it within a frame), every
// emitted frame stays stable (imitate() re-checks it); bad values are clear errors.
TEST(ImitationPipeline, OffsetAccelerationLimitSmoothsTheCoMShift) {
  const im::MocapRecording balance = oneLegBalance();
  im::ImitationParams params =
      im::ImitationParams::frameByFrame();  // dynamic_stepping overrides it
  params.upright_trunk = true;
  params.limit_offset_acceleration = true;
  const ImitationRun limited = imitate(balance, params);
  params.limit_offset_acceleration = false;
  const ImitationRun unlimited = imitate(balance, params);
  const auto largest_change = [&](const ImitationRun& run) {
    const double dt = 1.0 / run.rate;
    double largest = 0.0, previous_velocity = 0.0;
    for (size_t k = 1; k < run.frames.size(); ++k) {
      const double v = (run.frames[k].robot_offset - run.frames[k - 1].robot_offset) / dt;
      // the arrival at a foot (offset exactly 0 or 1) ends the last, shorter step
      const double o = run.frames[k].robot_offset;
      if (k > 1 && run.frames[k].retries == 0 && !run.frames[k].held && o > 0.0 && o < 1.0)
        largest = std::max(largest, std::abs(v - previous_velocity) / dt);
      previous_velocity = v;
    }
    return largest;
  };
  const double with_limit = largest_change(limited), without = largest_change(unlimited);
  std::cout << "largest offset acceleration: limited " << with_limit << " /s^2, unlimited "
            << without << " /s^2\n";
  EXPECT_EQ(limited.summary.held_frames, 0u);
  EXPECT_LE(with_limit, params.offset_acceleration * (1.0 + 1e-6) + 1e-6);
  EXPECT_GT(without, 5.0 * params.offset_acceleration);
  EXPECT_GT(limited.summary.single_support_frames, 20u);  // it still stands on one leg
  im::ImitationParams bad = im::ImitationParams::frameByFrame();
  bad.limit_offset_acceleration = true;
  bad.offset_acceleration = 0.0;
  EXPECT_THROW(im::ImitationPipeline(robot().model, robot().semantic, robot().config, bad),
               im::ImitationError);
  bad = {};
  bad.trunk_tilt_speed = -1.0;
  EXPECT_THROW(im::ImitationPipeline(robot().model, robot().semantic, robot().config, bad),
               im::ImitationError);
}

namespace {
// From FK of the emitted configurations (independent of the pipeline's bookkeeping), in the
// frame of the stance sole (the left one in double support): the cart-table ZMP of the CoM,
// p = c - z c_ddot / g (constant height), from central second differences at the input rate over
// three frames of one support mode, against the support polygon (sole rectangles of the support
// soles); and at every lift-off (double -> single support) the CoM and its capture point
// c + c_dot / omega (backward difference) against the stance sole.
struct DynamicCheck {
  double worst_zmp_m = 0.0;  ///< most negative signed distance of the ZMP to the polygon
  int zmp_outside = 0;       ///< frames with the ZMP more than 5 mm outside
  int frames_checked = 0;
  int lift_offs = 0;
  /// smallest signed distance at lift-off of the CoM to the stance sole shrunk by the margin and
  /// of the capture point to the stance sole
  double worst_lift_off_com_m = 1.0, worst_lift_off_xi_m = 1.0;
  double max_slide_m = 0.0;  ///< in-plane change of the sole difference in double support
  ImitationRun run;
};
DynamicCheck dynamicCheck(const im::MocapRecording& recording, const im::ImitationParams& params) {
  const core::Model& model = robot().model;
  DynamicCheck out;
  out.run = imitate(recording, params);  // every emitted frame re-checked there
  im::ImitationPipeline pipeline(model, robot().semantic, robot().config, params);
  pipeline.start(recording.metadata, &recording.frames.front());
  const auto& soles = pipeline.soles();
  core::Data data(model);
  struct Sample {
    im::SupportMode support;
    std::array<core::Transform, 2> sole;
    Eigen::Vector3d com;
  };
  std::vector<Sample> samples;
  for (const im::MocapFrame& frame : recording.frames) {
    const im::FrameResult& r = pipeline.process(frame);
    core::forwardKinematics(model, data, pipeline.configuration());
    samples.push_back({r.robot_support,
                       {core::framePose(model, data, soles[0].frame),
                        core::framePose(model, data, soles[1].frame)},
                       core::centerOfMass(model, data)});
  }
  const double dt = 1.0 / recording.metadata.frame_rate, g = 9.81;
  const auto stance = [](im::SupportMode m) { return m == im::SupportMode::Right ? 1 : 0; };
  // support polygon of `mode` in the xy plane of `frame`, shrunk by `shrink` (corners moved in)
  const auto polygon = [&](const Sample& s, const core::Transform& frame, im::SupportMode mode,
                           double shrink) {
    std::array<Eigen::Vector2d, 8> corners;
    size_t n = 0;
    for (size_t side = 0; side < 2; ++side) {
      if ((mode == im::SupportMode::Left && side == 1) ||
          (mode == im::SupportMode::Right && side == 0))
        continue;
      const core::Sole& sole = soles[side];
      for (const double x : {sole.min_x + shrink, sole.max_x - shrink})
        for (const double y : {sole.min_y + shrink, sole.max_y - shrink})
          corners[n++] = (frame.inverse() * (s.sole[side] * Eigen::Vector3d(x, y, 0.0))).head<2>();
    }
    return core::convexHull(std::span<const Eigen::Vector2d>(corners.data(), n));
  };
  Eigen::Vector3d last_difference = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < samples.size(); ++k) {
    const Sample& s = samples[k];
    if (s.support == im::SupportMode::Double) {
      const core::Transform rel = s.sole[0].inverse() * s.sole[1];
      if (k > 0 && samples[k - 1].support == im::SupportMode::Double)
        out.max_slide_m =
            std::max(out.max_slide_m, (rel.translation - last_difference).head<2>().norm());
      last_difference = rel.translation;
    }
    if (k > 0 && k + 1 < samples.size() && samples[k - 1].support == s.support &&
        samples[k + 1].support == s.support) {
      const int st = stance(s.support);
      const auto local = [&](size_t i) {
        return Eigen::Vector3d(samples[i].sole[static_cast<size_t>(st)].inverse() * samples[i].com);
      };
      const Eigen::Vector3d c = local(k);
      const Eigen::Vector3d a = (local(k + 1) - 2.0 * c + local(k - 1)) / (dt * dt);
      // the linear inverted pendulum's (constant height): vertical accelerations are left out
      const Eigen::Vector2d zmp = c.head<2>() - c.z() * a.head<2>() / g;
      const double d =
          core::signedDistance(polygon(s, s.sole[static_cast<size_t>(st)], s.support, 0.0), zmp);
      out.worst_zmp_m = std::min(out.worst_zmp_m, d);
      out.zmp_outside += d < -0.005 ? 1 : 0;
      ++out.frames_checked;
    }
    if (k > 0 && samples[k - 1].support == im::SupportMode::Double &&
        s.support != im::SupportMode::Double) {
      // lift-off: the CoM of the last double-support frame over the stance sole shrunk by the
      // stability margin, its capture point over the stance sole
      ++out.lift_offs;
      const size_t side = static_cast<size_t>(stance(s.support));
      const Sample& before = samples[k - 1];
      const core::Transform frame = before.sole[side];
      const Eigen::Vector3d c = frame.inverse() * before.com;
      const Eigen::Vector3d c0 = frame.inverse() * samples[k >= 2 ? k - 2 : k - 1].com;
      const double omega = std::sqrt(g / c.z());
      const Eigen::Vector2d xi = c.head<2>() + (c - c0).head<2>() / dt / omega;
      out.worst_lift_off_com_m =
          std::min(out.worst_lift_off_com_m,
                   core::signedDistance(polygon(before, frame, s.support, params.stability_margin),
                                        c.head<2>()));
      out.worst_lift_off_xi_m =
          std::min(out.worst_lift_off_xi_m,
                   core::signedDistance(polygon(before, frame, s.support, 0.0), xi));
    }
  }
  return out;
}
}  // namespace

// dynamic_stepping (default): on the CMU walk the feet stay planted in double support, the
// cart-table ZMP of the emitted CoM leaves the support polygon in far fewer frames than with the
// seed's velocity limit (frame by frame, which reverses the offset within a frame: the ZMP then
// leaves it by metres). With a fast capture point (rate 1, where the robot steps during the
// walk) a foot is lifted only with the CoM over the shrunk stance sole and its capture point
// over the sole; at the default rate the walk's single supports are too short to lift a foot.
// Every frame passes the independent check (imitate()).
TEST(ImitationPipeline, DynamicSteppingKeepsTheZmpInsideTheSupport) {
  const std::optional<im::MocapRecording> walk = shared("cmu_131_01_walk.bvh");
  if (!walk) GTEST_SKIP() << "shared recording not available";
  im::ImitationParams params;
  params.capture_point_rate = 1.0;
  // as measured: with the swing foot free in the trunk frame (issue 18) the walk at rate 1
  // holds 4 frames (the default rate steps on the one-leg motions only; docs/imitation.md)
  params.swing_foot_in_trunk_frame = false;
  const DynamicCheck dynamic = dynamicCheck(*walk, params);
  const DynamicCheck slow = dynamicCheck(*walk, {});
  const DynamicCheck seed_rule = dynamicCheck(*walk, im::ImitationParams::frameByFrame());
  print("cmu walk, dynamic stepping at rate 1", dynamic.run.summary);
  print("cmu walk, default (rate 0.25)", slow.run.summary);
  EXPECT_EQ(slow.run.summary.unstable_frames, 0u);
  EXPECT_EQ(slow.run.summary.held_frames, 0u);
  EXPECT_EQ(slow.lift_offs, 0);
  EXPECT_LT(slow.max_slide_m, 0.005);
  EXPECT_LT(4 * slow.zmp_outside, seed_rule.zmp_outside);
  for (const auto& [name, c] : {std::pair{"rate 1", &dynamic}, std::pair{"rate 0.25", &slow},
                                std::pair{"frame by frame", &seed_rule}})
    std::cout << name << ": cart-table ZMP outside the support polygon by up to "
              << -1e2 * c->worst_zmp_m << " cm, " << c->zmp_outside << " of " << c->frames_checked
              << " frames more than 5 mm; " << c->lift_offs << " lift-offs, CoM at least "
              << 1e2 * c->worst_lift_off_com_m
              << " cm inside the shrunk stance sole, capture point " << 1e2 * c->worst_lift_off_xi_m
              << " cm inside the sole; feet slide at most " << 1e3 * c->max_slide_m
              << " mm per double-support frame\n";
  EXPECT_EQ(dynamic.run.summary.unstable_frames, 0u);
  EXPECT_EQ(dynamic.run.summary.held_frames, 0u);
  EXPECT_GE(dynamic.run.summary.support_changes, 6u);  // it steps
  EXPECT_GT(dynamic.lift_offs, 2);
  // the gate uses the pipeline's pendulum state; the emitted CoM is that of the foot IK (0.1 mm)
  // after three shift passes
  EXPECT_GE(dynamic.worst_lift_off_com_m, -5e-4);
  EXPECT_GE(dynamic.worst_lift_off_xi_m, 0.0);
  EXPECT_LT(dynamic.max_slide_m, 0.005);
  EXPECT_GT(seed_rule.max_slide_m, 0.005);
  // the ZMP leaves the support far less often (what remains: the single-support realization,
  // docs/imitation.md)
  EXPECT_LT(4 * dynamic.zmp_outside, seed_rule.zmp_outside);
  EXPECT_GT(-seed_rule.worst_zmp_m, 1.0);
}
