#pragma once
// The work behind `mobimo ptrm build|bench` and `mobimo manip run` as library calls with typed
// results, and the JSON objects the CLI prints:
//
//   manip::PtrmMap map = manip::buildPtrmForRobot({.nodes = 5000});      // omniRob, upright
//   manip::PtrmBenchRun bench = manip::runPtrmBench({.file = "upright.h5",
//                                                    .world = "worlds/lab.yaml", .at = "table"});
//   std::cout << manip::toJson(bench).dump(2);
//
// Bad input (a corrupt map file, a map of another chain, unknown furniture, object or action)
// throws std::invalid_argument, PtrmFileError or world::WorldError with one line naming it.
#include <mobimo/manip/ptrm.hpp>
#include <mobimo/manip/ptrm_bench.hpp>
#ifdef MOBIMO_MANIP_HAS_WORLD
#include <mobimo/manip/skills.hpp>
#endif

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>

namespace mobimo::manip {

struct PtrmBuildRequest {
  std::string robot = "models/omnirob.urdf";  ///< URDF
  std::string chain = "lwr_link_0:tcp";       ///< ROOT:TIP
  std::string reference = "base_link";        ///< x forward, z up (ignored when absent)
  std::string orientation = "upright";        ///< orientationPresets()
  int nodes = 5000, threads = 0;
  double radius = 0.10, min_height = -0.6;
  std::uint64_t seed = 1;
  bool faithful = false;  ///< the seed's map: no consistent configurations, no pruning
};

/// Load the robot, build the map (PtrmBuildOptions from the request). Throws
/// std::invalid_argument on a bad chain or option.
PtrmMap buildPtrmForRobot(const PtrmBuildRequest& request);
/// `ptrm build --json`.
nlohmann::json toJson(const PtrmMap& map, const PtrmBuildRequest& request, const std::string& out);

#ifdef MOBIMO_MANIP_HAS_WORLD

struct PtrmBenchRequest {
  std::string file, world, at;  ///< map (HDF5), world file, furniture (empty: the first)
  int queries = 100;
  std::uint64_t seed = 1;
  double ompl_time_s = 1.0;  ///< RRTConnect budget per query
  double standoff = 0.70;    ///< arm base from the work point [m]
  bool ompl = true;
  bool eager = false;     ///< eager A* instead of lazy
  bool faithful = false;  ///< the seed's query: eager A*, no node configurations
  std::function<void(int, int)> progress;
};

struct PtrmBenchRun {
  PtrmBenchRequest request;
  PtrmQueryOptions query;  ///< what PTRM ran with
  std::string furniture;
  std::size_t nodes = 0;
  PtrmBenchResult result;
};

/// Load the map and world, put the robot in front of the furniture, run benchPtrm.
PtrmBenchRun runPtrmBench(const PtrmBenchRequest& request);
/// `ptrm bench --json`; `per_query` adds every reachable query.
nlohmann::json toJson(const PtrmBenchRun& run, bool per_query = false);

struct ManipRunRequest {
  std::string world, action, map_dir;
  double standoff = 0.70;  ///< arm base from the object (person: hand or mouth) when placed [m]
};

struct ManipRun {
  std::string action;
  std::unique_ptr<ManipSetup> setup;
  std::unique_ptr<world::WorldState> state;  ///< after the skill
  bool base_placed = false;                  ///< the robot was put in front of the place
  world::SkillResult result;
  SkillReport report;
};

/// Parse the action, place the robot when it is not at the action's place, run the skill.
ManipRun runManipAction(const ManipRunRequest& request);
/// The SVG of the chosen PTRM path over its map (Fig. 6.6), when the skill planned one.
std::optional<std::string> manipRunSvg(ManipRun& run);
/// `manip run --json`.
nlohmann::json toJson(const ManipRun& run);

#endif

}  // namespace mobimo::manip
