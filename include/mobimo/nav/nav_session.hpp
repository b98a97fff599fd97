#pragma once
// The work behind `mobimo nav plan|run|bench|approach` as library calls with typed results:
// a NavSession (grid map, the robot's footprint in its travel pose, noise) from files, one
// query planned, validated and optionally tracked, and the JSON objects the CLI prints.
//
//   nav::NavSession session = nav::NavSession::fromFiles({.map = "map.yaml"});
//   nav::NavQuery query = nav::runNavQuery(session, {.from = {5.5, 12.6, 0}, .to = {12, 6, 1.57}});
//   std::cout << nav::toJson(query, {}).dump(2);
//
// Errors in the inputs (a corrupt map or world file, a pose outside the map, a travel pose of
// the wrong size) throw std::invalid_argument or world::WorldError with one line naming the file.
#include <mobimo/nav/nav_bench.hpp>
#include <mobimo/nav/navigation.hpp>

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace mobimo::nav {

struct NavSessionOptions {
  std::string map;                             ///< map_server YAML (+ PGM)
  std::string world;                           ///< world file: robot, travel pose, noise
  std::string robot = "models/omnirob.urdf";   ///< URDF when no world file
  std::optional<Eigen::VectorXd> travel_pose;  ///< arm joints while driving (overrides)
  double clearance = 0.04, time_limit_s = 1.0, refine_s = 0.0;
  bool faithful = false, carrot = false;
};

/// Everything a query needs: the navigator (map, footprint, checker), the robot model and the
/// execution noise. Owns its members (heap: safe to move).
struct NavSession {
  world::NoiseParams noise;
  std::unique_ptr<core::Model> model;
  std::string urdf;
  Eigen::VectorXd q_travel;
  std::unique_ptr<Navigator> navigator;
  bool faithful = false, carrot = false;
  static NavSession fromFiles(const NavSessionOptions& options);
};

struct NavQueryOptions {
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  std::uint64_t seed = 1;
  bool octomap = false;     ///< check with FCL against the extruded OctoMap (the seed's check)
  bool execute = false;     ///< track the path on the simulated base
  bool keep_trees = false;  ///< for pictures
};

struct NavQuery {
  bool solved = false;  ///< planned and accepted by the validator
  std::string reason;   ///< why not (empty when solved or only the tracking failed)
  BasePlan plan;
  ValidationResult path_check, trajectory_check;
  control::TrackResult track;  ///< when executed
  bool executed = false, octomap = false;
  bool ok() const { return solved && (!executed || track.arrived); }
};

/// Throws std::invalid_argument "OPTION: pose (x, y) lies outside the map FILE (...)".
void checkInsideMap(const NavSession& session, const Eigen::Vector3d& pose, const char* option,
                    const std::string& map_file);
/// Plan (and track with `execute`) one query; start and goal must lie inside the map.
NavQuery runNavQuery(const NavSession& session, const NavQueryOptions& options);
/// The SVG picture of a query (Fig. 6.5) written to `path`; throws std::invalid_argument.
void writeNavQuerySvg(const NavSession& session, const NavQuery& query,
                      const NavQueryOptions& options, const std::string& path);

struct NavApproachOptions {
  std::string world, irm, target, object, holding;  ///< files and names (object, holding optional)
  double resolution = 0.05, clearance = 0.04;
  bool carrot = false;
  std::function<void(const std::string&)> log;  ///< progress lines (loading the map)
};

/// The approach skill from files: world, navigator on its grid, the IRM's stances, approach.
struct NavApproachRun {
  std::unique_ptr<world::WorldState> state;  ///< after the skill
  world::SkillResult result;
  ApproachReport report;
};
/// Throws std::invalid_argument (unknown target or object, unreadable IRM) or world::WorldError.
NavApproachRun runNavApproach(const NavApproachOptions& options);

/// `nav plan|run --json`.
nlohmann::json toJson(const NavQuery& query, const NavSession& session);
/// `nav bench --json`.
nlohmann::json toJson(const NavBenchResult& result, const NavSession& session);
/// `nav approach --json`.
nlohmann::json toJson(const NavApproachRun& run);

}  // namespace mobimo::nav
