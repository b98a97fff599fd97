// The viewer's data of a planned path (path_view.hpp): playback frames interpolate the
// waypoints linearly (checked against hand-computed configurations), a base translation moves
// the end effector by exactly that distance in the task frame without rotating it (so a
// rotation-only constraint is never violated), the scene's obstacles and bounds are drawn, and
// bad path files are named.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/plan/path_view.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace mobimo::plan {
namespace {

const std::string kScene = std::string(MOBIMO_SOURCE_DIR) + "/scenes/plan/collision_free.yaml";

struct TempFile {
  std::string path;
  explicit TempFile(const std::string& text) {
    path = (std::filesystem::temp_directory_path() /
            ("mobimo_path_view_" + std::to_string(::getpid()) + ".json"))
               .string();
    std::ofstream(path) << text;
  }
  ~TempFile() { std::filesystem::remove(path); }
};

const Eigen::VectorXd kStart =
    (Eigen::VectorXd(10) << 0, 0, 0, 0, 0.5, 0, -1.2, 0, 0.6, 0).finished();

nlohmann::json pathFile(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return {{"waypoints",
           {std::vector<double>(a.data(), a.data() + a.size()),
            std::vector<double>(b.data(), b.data() + b.size())}}};
}

TEST(PathView, FramesInterpolateTheWaypointsLinearly) {
  Eigen::VectorXd goal = kStart;
  goal[0] = 1.0;
  goal[4] = -0.5;
  const TempFile file(pathFile(kStart, goal).dump());
  const PathView v = pathView(file.path, kScene);
  ASSERT_EQ(v.frames.size(), static_cast<std::size_t>(kPathViewStepsPerSegment + 1));
  for (int k = 0; k <= kPathViewStepsPerSegment; ++k) {
    const PathViewFrame& f = v.frames[static_cast<std::size_t>(k)];
    EXPECT_NEAR(f.time, 0.1 * k, 1e-12);
    EXPECT_NEAR(f.q[0], 0.1 * k, 1e-12);
    EXPECT_NEAR(f.q[4], 0.5 - 0.1 * k, 1e-12);
    EXPECT_EQ(f.q[6], -1.2);
  }
  EXPECT_FALSE(v.constraint.has_value());
  EXPECT_EQ(v.waypoints, 2u);
  EXPECT_EQ(v.variable_names.front(), "base_x");
  EXPECT_EQ(v.ee_link, "tcp");
  const scene::Scene s = scene::loadScene(kScene);
  EXPECT_EQ(v.obstacles.size(), s.obstacles.size());
  EXPECT_EQ(v.bounds_min.z(), 0.0);
  EXPECT_EQ(v.bounds_max, s.bounds_max);
  const nlohmann::json j = toJson(v);
  EXPECT_EQ(j["kind"], "path");
  EXPECT_EQ(j["frames"].size(), v.frames.size());
  EXPECT_EQ(j["frames"][3]["joints"]["base_x"].get<double>(), v.frames[3].q[0]);
  EXPECT_FALSE(j.contains("plot"));
  EXPECT_FALSE(j["frames"][0].contains("deviation"));
  EXPECT_EQ(j["obstacles"].size(), s.obstacles.size());
}

TEST(PathView, ABaseTranslationMovesTheToolWithoutRotatingIt) {
  const core::Model model =
      core::buildModelFromUrdfFile(std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf");
  core::Data data(model);
  core::forwardKinematics(model, data, kStart);
  const core::Transform ee0 = core::framePose(model, data, model.frameIndex("tcp"));
  const Eigen::Vector3d rpy = core::rpyFromRotation(ee0.rotation);
  Eigen::VectorXd goal = kStart;
  goal[0] += 0.3;  // the base moves 0.3 m along x, the arm keeps its joints
  nlohmann::json file = pathFile(kStart, goal);
  file["task_frame"] = {{"xyz", {ee0.translation.x(), ee0.translation.y(), ee0.translation.z()}},
                        {"rpy", {rpy.x(), rpy.y(), rpy.z()}}};
  file["t_cc"] = {0, 0, 0, 1, 0, 1};
  file["bounds"] = {{0, 0}, {0, 0}, {0, 0}, {-0.1745, 0.1745}, {0, 0}, {-0.1745, 0.1745}};
  const TempFile path(file.dump());
  const PathView v = pathView(path.path, kScene);
  ASSERT_TRUE(v.constraint.has_value());
  for (int k = 0; k <= kPathViewStepsPerSegment; ++k) {
    const PathViewFrame& f = v.frames[static_cast<std::size_t>(k)];
    EXPECT_NEAR(f.displacement.head<3>().norm(), 0.03 * k, 1e-9) << k;
    EXPECT_NEAR(f.displacement.tail<3>().norm(), 0.0, 1e-9) << k;
    EXPECT_EQ(f.violation, 0.0) << k;  // only roll and yaw are bounded
  }
  const nlohmann::json j = toJson(v);
  ASSERT_TRUE(j.contains("plot"));
  ASSERT_EQ(j["plot"]["lines"].size(), 2u);  // roll and yaw, the constrained coordinates
  EXPECT_EQ(j["plot"]["lines"][0]["label"], "roll");
  EXPECT_EQ(j["plot"]["lines"][1]["label"], "yaw");
  // bounding the position instead: the translation now violates it, not at the start
  file["t_cc"] = {1, 1, 1, 0, 0, 0};
  const TempFile bounded(file.dump());
  const PathView w = pathView(bounded.path, kScene);
  EXPECT_EQ(w.frames.front().violation, 0.0);
  // bounds [0, 0]: the violation is the largest position component, >= 0.3 m / sqrt(3)
  EXPECT_NEAR(w.frames.back().violation,
              w.frames.back().displacement.head<3>().cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(w.frames.back().violation, 0.3 / std::sqrt(3.0) - 1e-9);
}

std::string errorOf(const std::string& text) {
  const TempFile file(text);
  try {
    pathView(file.path, kScene);
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(file.path, 0), 0u) << message;
    return message.substr(file.path.size());
  }
  return "no error";
}

TEST(PathView, BadPathFilesAreNamed) {
  EXPECT_EQ(errorOf("{\"waypoints\": []}"),
            ": no 'waypoints' (a path file of `mobimo plan --out`)");
  EXPECT_EQ(errorOf("{\"waypoints\": [[0, 1]]}"), ": a waypoint has 2 values, the robot 10");
  EXPECT_EQ(errorOf("not json").rfind(": not JSON (", 0), 0u);
}

}  // namespace
}  // namespace mobimo::plan
