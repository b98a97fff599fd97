// The viewer's data of an imitation trajectory (trajectory_view.hpp) against physical
// invariants: the lowest sole on the floor, the NAO's left/right mirror symmetry in its zero
// posture, the support polygon around the supporting soles, the CoM inside it when standing;
// the human scaled to 0.55 m with its feet on the floor; every bad input named by file and line.
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/trajectory_view.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mocap_test_support.hpp"

namespace mobimo::imitation {
namespace {

const std::string kNao = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";

struct TempCsv {
  std::string path;
  explicit TempCsv(const std::string& text, const std::string& name = "traj.csv") {
    path = (std::filesystem::temp_directory_path() /
            ("mobimo_view_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + name))
               .string();
    std::ofstream(path) << text;
  }
  ~TempCsv() { std::filesystem::remove(path); }
};

TEST(TrajectoryView, StandingNaoIsOnTheFloorSymmetricAndStable) {
  const TempCsv csv("time,HeadYaw,LHipPitch\n0,0,0\n0.5,0.3,0\n");
  const TrajectoryView v = trajectoryView(csv.path, kNao);
  ASSERT_EQ(v.frames.size(), 2u);
  EXPECT_EQ(v.robot_urdf, "models/nao.urdf");
  EXPECT_FALSE(v.has_recording);
  for (const TrajectoryViewFrame& f : v.frames) {
    const Eigen::Vector3d l = f.links.at("l_sole"), r = f.links.at("r_sole");
    EXPECT_NEAR(std::min(l.z(), r.z()), 0.0, 1e-12);  // the lowest sole touches the floor
    EXPECT_NEAR(l.z(), r.z(), 1e-12);
    EXPECT_NEAR(l.y(), -r.y(), 1e-9);  // mirror symmetry of the zero posture
    EXPECT_NEAR(f.links.at("l_gripper").y(), -f.links.at("r_gripper").y(), 1e-9);
    EXPECT_TRUE(f.double_support);
    EXPECT_TRUE(f.stable);
    EXPECT_GT(f.margin_m, 0.0);
    // the CoM projection lies inside the polygon's bounding box, which spans both soles
    double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
    for (const Eigen::Vector2d& p : f.support) {
      xmin = std::min(xmin, p.x()), xmax = std::max(xmax, p.x());
      ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
    }
    EXPECT_GT(f.com.x(), xmin);
    EXPECT_LT(f.com.x(), xmax);
    EXPECT_LT(ymin, r.y());
    EXPECT_GT(ymax, l.y());
  }
  EXPECT_DOUBLE_EQ(v.frames[1].time, 0.5);
  EXPECT_DOUBLE_EQ(v.frames[1].joints.at("HeadYaw"), 0.3);
  // the bounds hold every drawn end frame
  for (const TrajectoryViewFrame& f : v.frames)
    for (const auto& [name, p] : f.links) {
      EXPECT_TRUE((p.array() >= v.bounds_min.array()).all()) << name;
      EXPECT_TRUE((p.array() <= v.bounds_max.array()).all()) << name;
    }
  const nlohmann::json j = toJson(v);
  EXPECT_EQ(j["kind"], "imitation");
  EXPECT_EQ(j["frames"][0]["support_mode"], "double");
  EXPECT_EQ(j["frames"][0]["root"].size(), 16u);
  EXPECT_EQ(j["frames"][0]["root"][14].get<double>(), v.frames[0].root.translation.z());
  EXPECT_EQ(j["plot"]["lines"][0]["values"].size(), 2u);
  EXPECT_FALSE(j.contains("human_bones"));
}

TEST(TrajectoryView, ABentLegLiftsItsSoleAndTheOtherFootSupportsAlone) {
  // the left leg folded (hip, knee, ankle pitch): its sole rises, the right one stands
  const TempCsv csv("time,LHipPitch,LKneePitch,LAnklePitch\n0,-0.6,1.2,-0.6\n");
  const TrajectoryViewFrame f = trajectoryView(csv.path, kNao).frames.at(0);
  const Eigen::Vector3d l = f.links.at("l_sole"), r = f.links.at("r_sole");
  EXPECT_NEAR(r.z(), 0.0, 1e-12);
  EXPECT_GT(l.z(), 0.01);
  EXPECT_FALSE(f.double_support);
  for (const Eigen::Vector2d& p : f.support)  // the polygon is the right sole alone
    EXPECT_LT((p - r.head<2>()).norm(), 0.12);
}

std::string errorOf(const std::string& text) {
  const TempCsv csv(text, "bad.csv");
  try {
    trajectoryView(csv.path, kNao);
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(csv.path, 0), 0u) << message;  // names the file first
    return message.substr(csv.path.size());
  }
  return "no error";
}

TEST(TrajectoryView, BadInputNamesFileAndLine) {
  EXPECT_EQ(errorOf(""), ":1: empty file, expected a CSV header");
  EXPECT_EQ(errorOf("t,HeadYaw\n0,0\n"),
            ":1: the header must start with 'time' (a trajectory CSV of imitate)");
  EXPECT_EQ(errorOf("time,Elbow\n0,0\n"), ":1: column 'Elbow' is no joint of " + kNao);
  EXPECT_EQ(errorOf("time,HeadYaw\n0,0\n0.1\n"), ":3: 1 values, expected 2");
  EXPECT_EQ(errorOf("time,HeadYaw\n0,abc\n"), ":2: 'abc' is not a finite number");
  EXPECT_EQ(errorOf("time,HeadYaw\n0,nan\n"), ":2: 'nan' is not a finite number");
  EXPECT_EQ(errorOf("time,HeadYaw\n"), ": no frames after the header");
}

TEST(TrajectoryView, TheHumanStandsBesideAtTheRobotsScale) {
  MOBIMO_REQUIRE_SHARED(recording, "mocap/test_mocap.mvnx");
  const MocapRecording human = loadMocapFile(recording);
  ASSERT_FALSE(human.frames.empty());
  const TempCsv csv("time,HeadYaw\n0,0\n1e6,0\n");  // 1e6 s: after the recording
  const TrajectoryView v = trajectoryView(csv.path, kNao, recording);
  ASSERT_TRUE(v.has_recording);
  std::size_t bones = 0;
  for (const int parent : human.metadata.segment_parents) bones += parent >= 0;
  EXPECT_EQ(v.human_bones.size(), bones);
  for (const TrajectoryViewFrame& f : v.frames) {
    ASSERT_TRUE(f.human.has_value());
    ASSERT_EQ(f.human->size(), human.frames[0].segments.size());
    double lo = 1e9, hi = -1e9;
    for (const Eigen::Vector3d& p : *f.human) lo = std::min(lo, p.z()), hi = std::max(hi, p.z());
    EXPECT_NEAR(lo, 0.0, 1e-12);                 // feet on the floor
    EXPECT_NEAR(hi, 0.55, 1e-9);                 // a human taller than 0.5 m is drawn 0.55 m tall
    EXPECT_NEAR((*f.human)[0].x(), 0.0, 1e-12);  // the pelvis 0.6 m to the robot's left
    EXPECT_NEAR((*f.human)[0].y(), 0.6, 1e-12);
  }
  // the last frame shows the recording's last frame (the latest not after its time)
  const auto& last = human.frames.back().segments;
  const auto& drawn = *v.frames.back().human;
  const double height = [&] {
    double lo = 1e9, hi = -1e9;
    for (const auto& s : last) lo = std::min(lo, s.position.z()), hi = std::max(hi, s.position.z());
    return hi - lo;
  }();
  EXPECT_NEAR((drawn[1] - drawn[0]).norm(),
              (last[1].position - last[0].position).norm() * 0.55 / height, 1e-9);
  EXPECT_TRUE(toJson(v).contains("human_bones"));
}

}  // namespace
}  // namespace mobimo::imitation
