// mobimo replay: a joint trajectory in a MuJoCo physics replay; does the robot stay up?
#include "cli.hpp"

#ifdef MOBIMO_HAS_IMITATION

#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/physics_replay.hpp>
#include <mobimo/imitation/robot_limbs.hpp>

#include <memory>

namespace mobimo::cli {

namespace im = mobimo::imitation;

namespace {

im::ReplayResult replayOnRobot(const core::Model& model, const std::string& robot_urdf,
                               const std::string& config_path,
                               const im::JointTrajectory& trajectory, const std::string& servo) {
  const core::SemanticDescription semantic = core::loadSemanticDescriptionFor(robot_urdf);
  const im::RobotLimbs limbs(model, semantic, im::loadRobotImitationConfig(config_path));
  im::ReplayOptions options;
  options.servo = im::ServoParams::named(servo);
  return im::replayTrajectory(model, limbs.soles(), trajectory, options);
}

}  // namespace

void addReplayCommand(CLI::App& app, Context& context) {
  CLI::App* replay = app.add_subcommand(
      "replay",
      "Replay a joint trajectory in a MuJoCo physics simulation and report whether the robot\n"
      "stays up: torso tilt under 15 deg and torso height within 3 cm of the planned one at\n"
      "every frame (the planned height is above the frame's support soles, so a crouch is not a\n"
      "fall). The trajectory is a CSV as `mobimo imitate --out traj.csv` writes it (time, then\n"
      "the URDF joint names, radians). Servos: stiff = the NAO's plain position servos (kp 200\n"
      "N m/rad legs, 100 others, torque within the URDF effort limits); soft = kp 20 / 10 with\n"
      "the static torque fed forward (docs/imitation.md, 'Physics replay').\n"
      "Example: mobimo imitate walk.bvh --out traj.csv && mobimo replay traj.csv --json");
  auto file = std::make_shared<std::string>();
  auto robot = std::make_shared<std::string>("models/nao.urdf");
  auto config = std::make_shared<std::string>();
  auto servo = std::make_shared<std::string>("stiff");
  auto json = std::make_shared<bool>(false);
  replay->add_option("TRAJECTORY", *file, "joint trajectory (.csv)")->required();
  replay->add_option("--robot", *robot, "URDF of the robot (SRDF beside it)")
      ->capture_default_str();
  replay->add_option("--config", *config,
                     "robot imitation config naming the soles (default: "
                     "config/robots/<robot>_imitation.yaml)");
  replay->add_option("--servo", *servo, "servo model: stiff or soft")->capture_default_str();
  replay->add_flag("--json", *json, "print one JSON object");
  replay->callback([file, robot, config, servo, json, &context] {
    if (!im::physicsReplayAvailable())
      throw InputError("replay: this mobimo was built without MuJoCo (libmujoco-dev)");
    const core::Model model = core::buildModelFromUrdfFile(*robot);
    const im::JointTrajectory trajectory = im::loadTrajectoryCsv(*file, model);
    const im::ReplayResult r = replayOnRobot(
        model, *robot, config->empty() ? im::defaultImitationConfigFor(*robot) : *config,
        trajectory, *servo);
    if (*json) {
      printJson(im::toJson(r));
    } else {
      std::cout << *file << ": " << r.frames << " frames, "
                << (r.fell ? "falls at frame " + std::to_string(r.fall_frame) : "stays up")
                << ", peak tilt " << r.peak_tilt_deg << " deg, torso at most "
                << r.max_torso_drop_cm << " cm below the plan\n";
    }
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_IMITATION
