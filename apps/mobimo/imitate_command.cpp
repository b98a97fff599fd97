// mobimo imitate: real-time whole-body imitation of a recording or a live MXTP stream (seed
// Chapter 2), one statically stable robot configuration per motion-capture frame.
#include "cli.hpp"

#ifdef MOBIMO_HAS_IMITATION

#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/imitation_json.hpp>
#include <mobimo/imitation/imitation_report.hpp>
#include <mobimo/imitation/imitation_run.hpp>
#include <mobimo/imitation/mxtp_udp.hpp>
#include <mobimo/imitation/recording_info.hpp>
#include <mobimo/imitation/trajectory_writer.hpp>

#include <csignal>
#include <memory>
#include <tuple>

namespace mobimo::cli {
namespace {

namespace im = mobimo::imitation;

struct ImitateOptions {
  std::string file, robot = "models/nao.urdf", config, out, report, stream, mapping, listen, naoqi;
  std::string servo = "stiff";
  double unit = 0.0, stall_ms = 200.0, blend_s = 2.0, timeout_s = 10.0;
  double capture_point_rate = 0.25;
  std::int64_t frames = -1;
  int calibrate_frames = 0;
  bool no_resume_blend = false, no_postprocess = false, faithful = false, frame_by_frame = false;
  bool no_keep_leg_height = false, no_retry = false, arm_branch_seeds = false;
  bool limit_arm_joint_speed = false, no_joint_speed_limit = false, replay = false, json = false;
  bool swing_foot_relative = false, head_gaze = false;
  double swing_foot_speed = im::StabilizationParams{}.swing_foot_speed;
};

volatile std::sig_atomic_t g_stop = 0;  // set by SIGINT / SIGTERM: the live loop ends

im::ImitationParams paramsOf(const ImitateOptions& o) {
  if (o.faithful && o.frame_by_frame)
    throw InputError("imitate: --faithful and --frame-by-frame exclude each other");
  im::ImitationParams params = o.faithful         ? im::ImitationParams::faithful()
                               : o.frame_by_frame ? im::ImitationParams::frameByFrame()
                                                  : im::ImitationParams{};
  params.capture_point_rate = o.capture_point_rate;
  params.postprocess = !o.no_postprocess;
  if (o.no_keep_leg_height) params.keep_leg_height = false;
  if (o.no_retry) params.retry_unstable = false;
  params.arm_branch_seeds = o.arm_branch_seeds;
  params.limit_arm_joint_speed = o.limit_arm_joint_speed;
  if (o.no_joint_speed_limit) params.limit_joint_speed = false;
  if (o.swing_foot_relative) params.swing_foot_in_trunk_frame = false;
  params.swing_foot_speed = o.swing_foot_speed;
  params.follow_head_gaze = o.head_gaze;
  return params;
}

void print(const ImitateOptions& o, const std::string& title,
           const std::vector<im::FrameResult>& results, double rate, nlohmann::json extra) {
  const im::ImitationSummary s = im::summarize(results, rate);
  if (!o.report.empty()) im::writeImitationReport(o.report, title, results, s);
  nlohmann::json out = im::toJson(s);
  for (const auto& [key, value] : extra.items()) out[key] = value;
  if (o.json) return printJson(out);
  std::cout << title << ": " << s.frames << " frames at " << s.rate_hz << " Hz, mean " << s.mean_ms
            << " ms (p99 " << s.p99_ms << ", max " << s.max_ms << "), hand error " << s.hand_err_cm
            << " cm, foot error " << s.foot_err_cm << " cm, " << s.unstable_frames
            << " unstable frames, " << s.single_support_frames << " single-support frames";
  if (out.contains("replay"))
    std::cout << "; replay: " << (out["replay"]["fell"].get<bool>() ? "falls" : "stays up")
              << ", peak tilt " << out["replay"]["peak_tilt_deg"] << " deg";
  std::cout << "\n";
}

void run(const ImitateOptions& o, const core::Model& model,
         const core::SemanticDescription& semantic, const im::RobotImitationConfig& config,
         im::ImitationPipeline& pipeline) {
  std::unique_ptr<im::TrajectoryWriter> writer;
  std::unique_ptr<im::TrajectoryStreamer> streamer;
  if (!o.out.empty()) writer = std::make_unique<im::TrajectoryWriter>(o.out, model);
  if (!o.stream.empty()) streamer = std::make_unique<im::TrajectoryStreamer>(o.stream, model);
  const auto emit = [&](double time, std::int64_t frame, const Eigen::VectorXd& q) {
    if (writer) writer->write(time, q);
    if (streamer) streamer->send(time, frame, q);
  };
  if (o.file.empty()) {  // live: the shared loop of imitation/live_imitation.hpp
    im::mxtp::ReceiverOptions endpoint;
    std::tie(endpoint.host, endpoint.port) = im::mxtp::parseEndpoint(o.listen);
    im::mxtp::Receiver receiver(endpoint);
    for (const int signal : {SIGINT, SIGTERM}) std::signal(signal, [](int) { g_stop = 1; });
    const im::LiveImitationOptions live{o.frames,    o.stall_ms,         o.blend_s,
                                        o.timeout_s, o.calibrate_frames, !o.no_resume_blend};
    im::LiveImitationResult result;
    try {
      result = im::runLiveImitation(
          receiver, pipeline, live, [&](const im::LiveOutput& x) { emit(x.time, x.index, *x.q); },
          [] { return g_stop != 0; });
    } catch (const im::MocapError& e) {
      throw InputError(o.listen + ": " + e.what());
    }
    for (const std::string& message : result.dropped_messages)
      std::cerr << "mobimo imitate: dropped frame: " << message << "\n";
    if (result.frames.empty()) throw InputError(o.listen + ": no frames imitated");
    if (writer) writer->close();
    return print(o, o.listen, result.frames, result.rate_hz, im::liveCountersJson(result));
  }
  const std::unique_ptr<im::MocapReader> reader = im::openRecording(o.file, {o.mapping, o.unit});
  const im::RecordingRun run = im::imitateRecording(pipeline, *reader, o.frames, emit);
  if (writer) writer->close();
  nlohmann::json extra = {{"joint_speed_limit", pipeline.params().limit_joint_speed}};
  if (pipeline.params().limit_joint_speed) {  // the cost of the limit: the same run without it
    const std::unique_ptr<im::MocapReader> again = im::openRecording(o.file, {o.mapping, o.unit});
    extra["without_joint_speed_limit"] = im::speedLimitCostJson(im::imitateWithoutJointSpeedLimit(
        model, semantic, config, pipeline.params(), *again, o.frames));
  }
  if (!o.naoqi.empty())
    im::writeNaoqiTrajectory(o.naoqi, model, run.trajectory, im::lockedJoints(config));
  if (o.replay) {
    im::ReplayOptions replay;
    replay.servo = im::ServoParams::named(o.servo);
    extra["replay"] =
        im::toJson(im::replayTrajectory(model, pipeline.soles(), run.trajectory, replay));
  }
  print(o, o.file, run.frames, run.rate_hz, extra);
}

}  // namespace

void addImitateCommand(CLI::App& app, Context& context) {
  CLI::App* c = app.add_subcommand(
      "imitate",
      "Whole-body imitation of a motion-capture recording (MVNX, BVH of any common skeleton) or\n"
      "a live MXTP stream: posture mapping, DLS IK, CoM offset control, support-mode FSM and\n"
      "foot retargeting (seed Chapter 2); by default the CoM moves as an inverted pendulum on\n"
      "planted feet, no joint moves faster than its URDF velocity limit, and every emitted frame\n"
      "is checked for static stability. --naoqi writes the trajectory for ALMotion, --replay\n"
      "checks it in a MuJoCo physics replay (docs/imitation.md).\n"
      "Example: mobimo imitate walk.bvh --out traj.csv --naoqi traj_naoqi.json --replay --json");
  auto o = std::make_shared<ImitateOptions>();
  c->add_option("FILE", o->file, "recording (.mvnx, .bvh)");
  c->add_option("--robot", o->robot, "URDF of the robot (SRDF beside it)")->capture_default_str();
  c->add_option("--config", o->config,
                "robot imitation config (default: config/robots/<robot>_imitation.yaml)");
  c->add_option("--out", o->out, "joint trajectory (.csv or .json)");
  c->add_option("--naoqi", o->naoqi,
                "JSON {names, angleLists, timeLists, isAbsolute} for ALMotion.angleInterpolation");
  c->add_option("--report", o->report, "HTML report with plots");
  c->add_option("--stream", o->stream, "send joint commands as JSON to udp://HOST:PORT");
  c->add_option("--mapping", o->mapping, "BVH mapping file (default: detected, see mocap info)");
  c->add_option("--unit", o->unit, "BVH metres per file unit (default: detected)");
  c->add_flag("--replay", o->replay, "replay the output in MuJoCo (adds \"replay\" to the JSON)");
  c->add_option("--servo", o->servo, "--replay servo model: stiff or soft")->capture_default_str();
  c->add_option("--listen", o->listen, "receive MXTP on HOST:PORT (e.g. 127.0.0.1:9763)");
  c->add_option("--frames", o->frames, "stop after N frames");
  c->add_option("--stall-ms", o->stall_ms, "live: a stall starts after this gap [ms]")
      ->capture_default_str();
  c->add_option("--blend", o->blend_s,
                "live: hold the last stable pose this long, then blend to the stance [s]")
      ->capture_default_str();
  c->add_option("--timeout", o->timeout_s, "live: give up after this long without data [s]")
      ->capture_default_str();
  c->add_option("--calibrate-frames", o->calibrate_frames,
                "live, no T-pose in the stream: the mean of the first N frames is the reference")
      ->capture_default_str();
  c->add_flag("--no-resume-blend", o->no_resume_blend,
              "live: after a stall jump to the live pose instead of approaching it");
  c->add_flag("--no-postprocess", o->no_postprocess, "skip the post-processing of section 2.5");
  c->add_flag("--faithful", o->faithful,
              "the seed's variant: every improvement off (docs/imitation.md, Improvements)");
  c->add_flag("--frame-by-frame", o->frame_by_frame,
              "the seed's frame-by-frame offset control (Fig. 2.4, Eq. 2.12 lean) with the other "
              "improvements: smaller errors, but feet that slide; a walk falls in the replay");
  c->add_option("--capture-point-rate", o->capture_point_rate,
                "default stepping: the capture point converges at this multiple of the "
                "pendulum's rate (<= 0.35 keeps a walking NAO's feet planted)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->add_flag("--no-keep-leg-height", o->no_keep_leg_height, "without the leg levelling");
  c->add_flag("--no-retry", o->no_retry, "hold failing frames instead of retrying them");
  c->add_flag("--arm-branch-seeds", o->arm_branch_seeds,
              "arms whose IK stops > 5 mm short also try the 3 nearest grid seeds (a branch "
              "switch; with the joint speed limit it takes several frames)");
  c->add_flag("--limit-arm-joint-speed", o->limit_arm_joint_speed,
              "with --no-joint-speed-limit: limit the arms' joint speeds only");
  c->add_flag("--no-joint-speed-limit", o->no_joint_speed_limit,
              "let joints exceed their URDF velocity limits (the output before issue 18)");
  c->add_flag("--swing-foot-relative", o->swing_foot_relative,
              "default stepping: place the swing foot relative to the stance foot (moved with "
              "the pelvis shift), as before the single-support accuracy of issue 18");
  c->add_option("--swing-foot-speed", o->swing_foot_speed,
                "default stepping: the lifted foot's speed in the trunk frame [m/s] (see "
                "docs/imitation.md for how the default was chosen)")
      ->capture_default_str();
  c->add_flag("--head-gaze", o->head_gaze,
              "head yaw and pitch follow the human head relative to the torso, within the head "
              "joints' limits and velocity limits (adds head_err_deg); off: the head stays still");
  c->add_flag("--json", o->json, "print one JSON object");
  c->callback([o, &context] {
    if (o->file.empty() == o->listen.empty())
      throw InputError("imitate: give either a FILE or --listen HOST:PORT");
    const core::Model model = core::buildModelFromUrdfFile(o->robot);
    const core::SemanticDescription semantic = core::loadSemanticDescriptionFor(o->robot);
    const im::RobotImitationConfig config = im::loadRobotImitationConfig(
        o->config.empty() ? im::defaultImitationConfigFor(o->robot) : o->config);
    im::ImitationPipeline pipeline(model, semantic, config, paramsOf(*o));
    run(*o, model, semantic, config, pipeline);
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_IMITATION
