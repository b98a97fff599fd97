// mobimo.manip: PTRM, the probabilistic task-space road-map of seed Section 6.4.2 (build, HDF5
// load/save, a query keeping the tip orientation), the PTRM-vs-RRTConnect benchmark and the
// manipulation skills (`mobimo ptrm build|bench`, `mobimo manip run`).
#include "bindings.hpp"

#include <mobimo/collision/collision_world.hpp>
#include <mobimo/manip/manip_session.hpp>
#include <mobimo/manip/ptrm_io.hpp>
#include <mobimo/manip/ptrm_planner.hpp>

namespace mobimo::python {

namespace {

namespace mn = mobimo::manip;

Eigen::MatrixXd positionsOf(const mn::PtrmMap& map) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(map.size()), 3);
  for (std::size_t i = 0; i < map.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = map.positions[i].transpose();
  return out;
}

Eigen::MatrixXd configurationsOf(const mn::PtrmMap& map) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(map.configurations.data(),
                                    static_cast<Eigen::Index>(map.size()), map.dof());
}

mn::PtrmMap build(const std::string& robot, const std::string& chain, const std::string& reference,
                  const std::string& orientation, int nodes, double radius, double min_height,
                  std::uint64_t seed, bool faithful, int threads) {
  mn::PtrmBuildRequest r;
  r.robot = robot;
  r.chain = chain;
  r.reference = reference;
  r.orientation = orientation;
  r.nodes = nodes;
  r.radius = radius;
  r.min_height = min_height;
  r.seed = seed;
  r.faithful = faithful;
  r.threads = threads;
  py::gil_scoped_release release;
  return mn::buildPtrmForRobot(r);
}

// A query planner on one map for one robot: the chain of the map, an ArmChecker with the
// robot's self-collision world (environment objects may be added), the base at the neutral pose
// unless set. Owns copies so that nothing dangles on the Python side.
class Planner {
 public:
  Planner(std::shared_ptr<RobotModel> robot, mn::PtrmMap map)
      : robot_(std::move(robot)),
        map_(std::make_unique<mn::PtrmMap>(std::move(map))),
        chain_(std::make_unique<core::Chain>(robot_->model, map_->root, map_->tip)),
        checker_(std::make_unique<mn::ArmChecker>(
            robot_->model, *chain_,
            collision::CollisionWorld::fromUrdfFile(robot_->model, robot_->urdf_path))),
        planner_(std::make_unique<mn::PtrmPlanner>(*map_)) {
    mn::checkPtrmFitsChain(*map_, robot_->model, *chain_);
  }

  mn::PtrmPath plan(const Eigen::VectorXd& q_start, const std::vector<Eigen::Matrix4d>& goals,
                    bool faithful) {
    checkSize(q_start, chain_->dof(), "q_start");
    if (goals.empty()) throw std::invalid_argument("goals: at least one tip pose");
    std::vector<core::Transform> targets;
    for (const Eigen::Matrix4d& g : goals) targets.push_back(toTransform(g));
    mn::PtrmQueryOptions options;
    if (faithful) {  // as `ptrm bench --faithful`: eager A*, no node configurations
      options.search = mn::PtrmSearch::Eager;
      options.node_configurations = false;
      options.goal_ik_fallback = false;
    }
    py::gil_scoped_release release;
    return planner_->plan(*checker_, q_start, targets, options);
  }

  void setBase(const Eigen::VectorXd& q_full) { checker_->setBaseConfiguration(q_full); }
  Eigen::VectorXd full(const Eigen::Ref<const Eigen::VectorXd>& q_arm) const {
    checkSize(q_arm, chain_->dof(), "q_arm");
    return checker_->fullConfiguration(q_arm);
  }
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q_arm) {
    checkSize(q_arm, chain_->dof(), "q_arm");
    return checker_->isValid(q_arm);
  }
  py::array_t<double> rootInWorld() const { return toMatrix(checker_->rootInWorld()); }
  const mn::PtrmMap& map() const { return *map_; }
  std::vector<int> shortestPath(int from, int to) {
    const int n = static_cast<int>(map_->size());
    if (from < 0 || from >= n || to < 0 || to >= n)
      throw std::invalid_argument("node index outside the map (" + std::to_string(n) + " nodes)");
    return planner_->shortestPath(from, to);
  }

 private:
  std::shared_ptr<RobotModel> robot_;
  std::unique_ptr<mn::PtrmMap> map_;
  std::unique_ptr<core::Chain> chain_;
  std::unique_ptr<mn::ArmChecker> checker_;
  std::unique_ptr<mn::PtrmPlanner> planner_;
};

#ifdef MOBIMO_MANIP_HAS_WORLD
mn::PtrmBenchRun bench(const std::string& file, const std::string& world_file,
                       const std::string& at, int queries, std::uint64_t seed, double ompl_time_s,
                       double standoff, bool ompl, bool eager, bool faithful) {
  if (queries <= 0) throw std::invalid_argument("queries must be positive");
  mn::PtrmBenchRequest r;
  r.file = file;
  r.world = world_file;
  r.at = at;
  r.queries = queries;
  r.seed = seed;
  r.ompl_time_s = ompl_time_s;
  r.standoff = standoff;
  r.ompl = ompl;
  r.eager = eager;
  r.faithful = faithful;
  py::gil_scoped_release release;
  return mn::runPtrmBench(r);
}

std::unique_ptr<mn::ManipRun> runAction(const std::string& world_file, const std::string& action,
                                        const std::string& map_dir, double standoff) {
  mn::ManipRunRequest r{world_file, action, map_dir, standoff};
  py::gil_scoped_release release;
  return std::make_unique<mn::ManipRun>(mn::runManipAction(r));
}
#endif

}  // namespace

void bindManip(py::module_& m) {
  m.doc() =
      "Manipulation (seed Section 6.4.2, docs/manipulation.md): PTRM, a task-space road-map of "
      "tip positions sharing one orientation (build, HDF5 files, queries that keep the "
      "orientation), its benchmark against OMPL's RRTConnect, and the manipulation skills. "
      "Builds, queries and benchmarks release the GIL.";

  py::class_<mn::PtrmMap>(m, "PtrmMap", "The road-map (plain data, chain root frame).")
      .def_readonly("robot", &mn::PtrmMap::robot)
      .def_readonly("root", &mn::PtrmMap::root)
      .def_readonly("tip", &mn::PtrmMap::tip)
      .def_readonly("joint_names", &mn::PtrmMap::joint_names)
      .def_readonly("orientation_name", &mn::PtrmMap::orientation_name)
      .def_readonly("orientation", &mn::PtrmMap::orientation,
                    "Tip orientation (3x3) of every node, root frame.")
      .def_readonly("edge_radius", &mn::PtrmMap::edge_radius)
      .def_readonly("seed", &mn::PtrmMap::seed)
      .def_readonly("hull_center", &mn::PtrmMap::hull_center)
      .def_readonly("hull_radius", &mn::PtrmMap::hull_radius)
      .def_readonly("min_height", &mn::PtrmMap::min_height)
      .def_readonly("candidates", &mn::PtrmMap::candidates)
      .def_readonly("consistent_configurations", &mn::PtrmMap::consistent_configurations)
      .def_readonly("pruned_edges", &mn::PtrmMap::pruned_edges)
      .def_readonly("build_s", &mn::PtrmMap::build_s)
      .def_property_readonly("nodes", &mn::PtrmMap::size)
      .def_property_readonly("edges", &mn::PtrmMap::edgeCount, "Undirected edges.")
      .def_property_readonly("dof", &mn::PtrmMap::dof)
      .def_property_readonly("positions", &positionsOf, "(nodes, 3) tip positions [m].")
      .def_property_readonly("configurations", &configurationsOf,
                             "(nodes, dof) the arm configuration of every node.")
      .def(
          "neighbours",
          [](const mn::PtrmMap& map, std::size_t node) {
            if (node >= map.size()) throw std::invalid_argument("node index outside the map");
            return std::vector<std::uint32_t>(map.targets.begin() + map.offsets[node],
                                              map.targets.begin() + map.offsets[node + 1]);
          },
          py::arg("node"), "Nodes joined to `node`, ascending.")
      .def(
          "pose",
          [](const mn::PtrmMap& map, std::size_t node) {
            if (node >= map.size()) throw std::invalid_argument("node index outside the map");
            return toMatrix(map.pose(node));
          },
          py::arg("node"), "Tip pose (4x4) of a node, root frame.");
  m.def("orientation_presets", &mn::orientationPresets, "Names build() accepts as orientation.");
  m.def("build", &build, py::arg("robot") = "models/omnirob.urdf",
        py::arg("chain") = "lwr_link_0:tcp", py::arg("reference") = "base_link",
        py::arg("orientation") = "upright", py::arg("nodes") = 5000, py::arg("radius") = 0.10,
        py::arg("min_height") = -0.6, py::arg("seed") = 1, py::arg("faithful") = false,
        py::arg("threads") = 0,
        "Build a map as `mobimo ptrm build`: chain 'ROOT:TIP', faithful=True the seed's map "
        "(no consistent configurations, no edge pruning).");
  m.def("save", &mn::savePtrm, py::arg("map"), py::arg("path"), ReleaseGil(),
        "Write the map (HDF5, readable with h5py).");
  m.def("load", &mn::loadPtrm, py::arg("path"), ReleaseGil(),
        "Read a map (PtrmFileError on an unreadable, corrupt or wrong-kind file).");

  py::class_<mn::PtrmPath>(m, "PtrmPath")
      .def_property_readonly(
          "status", [](const mn::PtrmPath& p) { return std::string(mn::toString(p.status)); })
      .def_property_readonly("solved", &mn::PtrmPath::solved)
      .def_readonly("goal", &mn::PtrmPath::goal, "Index of the goal reached.")
      .def_readonly("straight_line", &mn::PtrmPath::straight_line)
      .def_readonly("fallback", &mn::PtrmPath::fallback)
      .def_readonly("nodes", &mn::PtrmPath::nodes)
      .def_property_readonly(
          "waypoints",
          [](const mn::PtrmPath& p) {
            py::list out;
            for (const core::Transform& t : p.waypoints) out.append(toMatrix(t));
            return out;
          },
          "Tip poses (4x4, root frame): start, the nodes, the goal.")
      .def_property_readonly(
          "configurations",
          [](const mn::PtrmPath& p) {
            const Eigen::Index dof = p.configurations.empty() ? 0 : p.configurations[0].size();
            Eigen::MatrixXd out(static_cast<Eigen::Index>(p.configurations.size()), dof);
            for (std::size_t i = 0; i < p.configurations.size(); ++i)
              out.row(static_cast<Eigen::Index>(i)) = p.configurations[i].transpose();
            return out;
          },
          "(steps, dof) arm configuration at every IK step, start to goal.")
      .def_readonly("length_m", &mn::PtrmPath::length_m)
      .def_readonly("plan_ms", &mn::PtrmPath::plan_ms)
      .def_readonly("plan_cpu_ms", &mn::PtrmPath::plan_cpu_ms)
      .def_readonly("searches", &mn::PtrmPath::searches)
      .def_readonly("edges_checked", &mn::PtrmPath::edges_checked)
      .def_readonly("reason", &mn::PtrmPath::reason);

  py::class_<Planner>(m, "PtrmPlanner",
                      "Queries on one map for its robot (self-collision checked; the base at "
                      "the model's neutral pose unless set_base is called). One per thread.")
      .def(py::init<std::shared_ptr<RobotModel>, mn::PtrmMap>(), py::arg("model"), py::arg("map"),
           "model: the mobimo.core.Model the map was built for (ValueError when it does not fit).")
      .def("plan", &Planner::plan, py::arg("q_start"), py::arg("goals"),
           py::arg("faithful") = false,
           "Plan from the arm configuration q_start (dim dof) to the first reachable of the "
           "goal tip poses (4x4, chain root frame); faithful=True the seed's eager A*.")
      .def("set_base", &Planner::setBase, py::arg("q"),
           "Whole-body configuration (dim nq) whose non-arm joints place the base.")
      .def("full_configuration", &Planner::full, py::arg("q_arm"),
           "Whole-body configuration (dim nq) with the arm at q_arm.")
      .def("is_valid", &Planner::isValid, py::arg("q_arm"), "Joint limits and collision at q_arm.")
      .def("root_in_world", &Planner::rootInWorld, "World pose (4x4) of the chain root.")
      .def("shortest_path", &Planner::shortestPath, py::arg("from_node"), py::arg("to_node"),
           "A* on the map alone (every edge assumed valid): the node sequence, [] if none.")
      .def_property_readonly("map", &Planner::map, py::return_value_policy::reference_internal);

#ifdef MOBIMO_MANIP_HAS_WORLD
  py::class_<mn::PtrmBenchRun>(m, "PtrmBenchRun")
      .def_readonly("furniture", &mn::PtrmBenchRun::furniture)
      .def_readonly("nodes", &mn::PtrmBenchRun::nodes)
      .def_property_readonly("reachable",
                             [](const mn::PtrmBenchRun& r) { return r.result.reachable; })
      .def_property_readonly("ptrm_solved",
                             [](const mn::PtrmBenchRun& r) { return r.result.ptrm_solved; })
      .def_property_readonly("ompl_solved",
                             [](const mn::PtrmBenchRun& r) { return r.result.ompl_solved; })
      .def_property_readonly("success_rate",
                             [](const mn::PtrmBenchRun& r) { return r.result.success_rate; })
      .def_property_readonly("ompl_success_rate",
                             [](const mn::PtrmBenchRun& r) { return r.result.ompl_success_rate; })
      .def_property_readonly("query_ms_p99",
                             [](const mn::PtrmBenchRun& r) { return r.result.query_ms_p99; })
      .def_property_readonly("ompl_query_ms_p99",
                             [](const mn::PtrmBenchRun& r) { return r.result.ompl_query_ms_p99; })
      .def(
          "to_json",
          [](const mn::PtrmBenchRun& r, bool per_query) {
            return toPython(mn::toJson(r, per_query));
          },
          py::arg("per_query") = false, "The object `mobimo ptrm bench --json` prints.");
  m.def("bench", &bench, py::arg("map"), py::arg("world"), py::arg("at") = "",
        py::arg("queries") = 100, py::arg("seed") = 1, py::arg("ompl_time_s") = 1.0,
        py::arg("standoff") = 0.70, py::arg("ompl") = true, py::arg("eager") = false,
        py::arg("faithful") = false,
        "PTRM against RRTConnect on random grasp queries at furniture `at` of a world, as "
        "`mobimo ptrm bench` (map: an HDF5 file).");

  py::class_<mn::ManipRun>(m, "ManipRun")
      .def_readonly("action", &mn::ManipRun::action)
      .def_readonly("base_placed", &mn::ManipRun::base_placed)
      .def_property_readonly(
          "status",
          [](const mn::ManipRun& r) { return std::string(world::toString(r.result.status)); })
      .def_property_readonly("ok", [](const mn::ManipRun& r) { return r.result.ok(); })
      .def_property_readonly("reason", [](const mn::ManipRun& r) { return r.result.reason; })
      .def_property_readonly(
          "path", [](const mn::ManipRun& r) { return r.report.path; },
          "The main road-map query of the skill.")
      .def_property_readonly(
          "changes", [](const mn::ManipRun& r) { return r.report.changes; },
          "State changes, e.g. {'g6.on': 'omnirob'}.")
      .def(
          "to_json", [](const mn::ManipRun& r) { return toPython(mn::toJson(r)); },
          "The object `mobimo manip run --json` prints.");
  m.def("run", &runAction, py::arg("world"), py::arg("action"), py::arg("map_dir") = "",
        py::arg("standoff") = 0.70,
        "Run one manipulation action ('grasp omnirob g6 couch-table', ...) in a world, as "
        "`mobimo manip run` (maps of map_dir, built there when missing).");
#endif
}

}  // namespace mobimo::python
