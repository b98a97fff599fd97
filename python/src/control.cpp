// mobimo.control: the omniRob base (seed Appendix A.2, Eq. A.1 mecanum kinematics), the
// simulated base with wheel slip and localisation error, and the seed's closed-loop waypoint
// tracker (Section 6.4.1).
#include "bindings.hpp"

#include <mobimo/control/mecanum.hpp>
#include <mobimo/control/simulated_base.hpp>
#include <mobimo/control/waypoint_tracker.hpp>

namespace mobimo::python {

namespace {

namespace ct = mobimo::control;

// (n, 3) array of poses (x, y, theta) -> the library's pose list; ValueError on another shape.
std::vector<Eigen::Vector3d> posesFrom(const Eigen::Ref<const Eigen::MatrixXd>& poses,
                                       const char* what) {
  if (poses.cols() != 3)
    throw std::invalid_argument(std::string(what) + ": expected an (n, 3) array of x, y, theta");
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(poses.rows()));
  for (Eigen::Index i = 0; i < poses.rows(); ++i) out.emplace_back(poses.row(i).transpose());
  return out;
}

}  // namespace

Eigen::MatrixXd posesToArray(const std::vector<Eigen::Vector3d>& poses) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(poses.size()), 3);
  for (std::size_t i = 0; i < poses.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = poses[i].transpose();
  return out;
}

std::vector<Eigen::Vector3d> posesFromArray(const Eigen::Ref<const Eigen::MatrixXd>& poses,
                                            const char* what) {
  return posesFrom(poses, what);
}

void bindControl(py::module_& m) {
  m.doc() =
      "The omniRob base (seed Appendix A.2): mecanum kinematics (Eq. A.1), a simulated base "
      "with wheel slip and localisation error, the waypoint tracker (Section 6.4.1). Poses are "
      "(x, y, theta) in the map frame, twists (x_dot, y_dot, theta_dot) in the base frame.";

  py::class_<ct::MecanumParams>(m, "MecanumParams")
      .def(py::init([](double r, double a, double b, double max_wheel_speed) {
             return ct::MecanumParams{r, a, b, max_wheel_speed};
           }),
           py::arg("wheel_radius") = 0.0925, py::arg("half_track") = 0.268,
           py::arg("half_wheelbase") = 0.378, py::arg("max_wheel_speed") = 1.4,
           "r [m], a half the track [m], b half the wheelbase [m], rim speed limit [m/s].")
      .def_readwrite("wheel_radius", &ct::MecanumParams::wheel_radius)
      .def_readwrite("half_track", &ct::MecanumParams::half_track)
      .def_readwrite("half_wheelbase", &ct::MecanumParams::half_wheelbase)
      .def_readwrite("max_wheel_speed", &ct::MecanumParams::max_wheel_speed);
  m.def("wheel_speeds", &ct::wheelSpeeds, py::arg("params"), py::arg("twist"),
        "Eq. A.1: the four wheel angular speeds [rad/s] for a base twist.");
  m.def("base_twist", &ct::baseTwist, py::arg("params"), py::arg("wheel_speeds"),
        "The base twist of four wheel speeds (least squares when they disagree).");
  m.def(
      "limit_twist",
      [](const ct::MecanumParams& p, Eigen::Vector3d twist) {
        const double scale = ct::limitTwist(p, twist);
        return py::make_tuple(twist, scale);
      },
      py::arg("params"), py::arg("twist"),
      "(twist scaled so that no wheel exceeds max_wheel_speed, the scale in (0, 1]).");
  m.def("integrate_twist", &ct::integrateTwist, py::arg("pose"), py::arg("twist"), py::arg("dt"),
        "Pose after a constant body twist for dt seconds (exact on SE(2)).");
  m.def("wrap_angle", &ct::wrapAngle, py::arg("angle"), "Angle wrapped into (-pi, pi].");
  m.def("pose_error", &ct::poseError, py::arg("pose"), py::arg("target"),
        "Error of target seen from pose in the base frame: (dx, dy, dtheta).");

  py::class_<world::NoiseParams>(m, "NoiseParams",
                                 "Execution noise of the simulated base (a world file's noise).")
      .def(py::init([](std::uint64_t seed) {
             world::NoiseParams n;
             n.seed = seed;
             return n;
           }),
           py::arg("seed") = 1, "The defaults of a world file, with this seed.")
      .def_readwrite("seed", &world::NoiseParams::seed)
      .def_readwrite("velocity", &world::NoiseParams::velocity,
                     "std of the executed twist per component, fraction of the command")
      .def_readwrite("slip", &world::NoiseParams::slip,
                     "each wheel loses a uniform fraction in [0, slip] of its speed")
      .def_readwrite("localisation_xy", &world::NoiseParams::localisation_xy)
      .def_readwrite("localisation_theta", &world::NoiseParams::localisation_theta)
      .def_readwrite("localisation_tau", &world::NoiseParams::localisation_tau);

  py::class_<ct::SimulatedBase>(m, "SimulatedBase",
                                "A simulated mecanum base; deterministic for the noise seed.")
      .def(py::init<const world::NoiseParams&, const ct::MecanumParams&, const Eigen::Vector3d&>(),
           py::arg("noise"), py::arg("wheels"), py::arg("pose"))
      .def("step", &ct::SimulatedBase::step, py::arg("command"), py::arg("dt"),
           "Apply a commanded twist for dt seconds; returns the executed twist.")
      .def_property_readonly("pose", &ct::SimulatedBase::pose, "True pose (x, y, theta).")
      .def_property_readonly("estimate", &ct::SimulatedBase::estimate,
                             "The localisation estimate the tracker sees.")
      .def_property_readonly("wheel_speeds", &ct::SimulatedBase::wheelSpeeds,
                             "Last commanded wheel speeds [rad/s].")
      .def_property_readonly("wheel_params", &ct::SimulatedBase::wheelParams)
      .def("brake", &ct::SimulatedBase::brake, "Zero wheel speeds (the pose stays).");

  py::class_<ct::TrackerParams>(m, "TrackerParams", "Thresholds and gains of the tracker.")
      .def(py::init([](bool carrot) {
             ct::TrackerParams p;
             p.carrot = carrot;
             return p;
           }),
           py::arg("carrot") = false,
           "Defaults of the seed; carrot=True the improved target selection.")
      .def_readwrite("lin_max", &ct::TrackerParams::lin_max)
      .def_readwrite("rot_max", &ct::TrackerParams::rot_max)
      .def_readwrite("lin_min", &ct::TrackerParams::lin_min)
      .def_readwrite("rot_min", &ct::TrackerParams::rot_min)
      .def_readwrite("goal_lin", &ct::TrackerParams::goal_lin)
      .def_readwrite("goal_rot", &ct::TrackerParams::goal_rot)
      .def_readwrite("gain_lin", &ct::TrackerParams::gain_lin)
      .def_readwrite("gain_rot", &ct::TrackerParams::gain_rot)
      .def_readwrite("max_speed", &ct::TrackerParams::max_speed)
      .def_readwrite("max_turn_rate", &ct::TrackerParams::max_turn_rate)
      .def_readwrite("carrot", &ct::TrackerParams::carrot)
      .def_readwrite("stop_at_corners", &ct::TrackerParams::stop_at_corners)
      .def_readwrite("corner_angle", &ct::TrackerParams::corner_angle)
      .def_readwrite("corner_lin", &ct::TrackerParams::corner_lin)
      .def_readwrite("dt", &ct::TrackerParams::dt);

  py::class_<ct::WaypointTracker>(m, "WaypointTracker")
      .def(py::init([](const Eigen::Ref<const Eigen::MatrixXd>& waypoints,
                       const ct::TrackerParams& params) {
             return ct::WaypointTracker(posesFrom(waypoints, "waypoints"), params);
           }),
           py::arg("waypoints"), py::arg("params") = ct::TrackerParams{},
           "Track (n, 3) waypoints (x, y, theta), n >= 1.")
      .def("update", &ct::WaypointTracker::update, py::arg("estimate"),
           "One control step: the twist to command (zero once arrived).")
      .def_property_readonly("arrived", &ct::WaypointTracker::arrived)
      .def_property_readonly("target", &ct::WaypointTracker::target, "Index of the target.")
      .def_property_readonly(
          "waypoints", [](const ct::WaypointTracker& t) { return posesToArray(t.waypoints()); });
  m.def(
      "densify_path",
      [](const Eigen::Ref<const Eigen::MatrixXd>& path, double max_step_m, double max_step_rad) {
        return posesToArray(ct::densifyPath(posesFrom(path, "path"), max_step_m, max_step_rad));
      },
      py::arg("path"), py::arg("max_step_m") = 0.1, py::arg("max_step_rad") = 0.1,
      "Waypoints no farther apart than the steps (edges subdivided, heading the short way).");
  m.def(
      "distance_to_path",
      [](const Eigen::Ref<const Eigen::MatrixXd>& path, const Eigen::Vector2d& p) {
        return ct::distanceToPath(posesFrom(path, "path"), p);
      },
      py::arg("path"), py::arg("point"), "Distance [m] of (x, y) from the path's polyline.");

  py::class_<ct::TrackResult>(m, "TrackResult")
      .def_readonly("arrived", &ct::TrackResult::arrived)
      .def_readonly("interrupted", &ct::TrackResult::interrupted)
      .def_readonly("duration_s", &ct::TrackResult::duration_s, "Simulated time [s].")
      .def_readonly("final_pose", &ct::TrackResult::final_pose)
      .def_readonly("final_estimate", &ct::TrackResult::final_estimate)
      .def_readonly("final_error_m", &ct::TrackResult::final_error_m)
      .def_readonly("final_error_rad", &ct::TrackResult::final_error_rad)
      .def_readonly("max_tracking_error_m", &ct::TrackResult::max_tracking_error_m)
      .def_readonly("max_wheel_rim_speed", &ct::TrackResult::max_wheel_rim_speed)
      .def_property_readonly(
          "trajectory", [](const ct::TrackResult& r) { return posesToArray(r.trajectory); },
          "(steps + 1, 3) true poses, the first the start.");
  m.def(
      "track_path",
      [](const Eigen::Ref<const Eigen::MatrixXd>& path, ct::SimulatedBase& base,
         const ct::TrackerParams& params, double time_limit_s) {
        const std::vector<Eigen::Vector3d> poses = posesFrom(path, "path");
        py::gil_scoped_release release;
        return ct::trackPath(poses, base, params, {}, time_limit_s);
      },
      py::arg("path"), py::arg("base"), py::arg("params") = ct::TrackerParams{},
      py::arg("time_limit_s") = 300.0,
      "Run the tracker on the simulated base until arrival or time_limit_s of simulated time.");
}

}  // namespace mobimo::python
