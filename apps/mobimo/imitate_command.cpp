// mobimo imitate: real-time whole-body imitation of a recording or a live MXTP stream (seed
// Chapter 2), one statically stable robot configuration per motion-capture frame.
#include "cli.hpp"

#ifdef MOBIMO_HAS_IMITATION

#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/imitation_json.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/imitation_report.hpp>
#include <mobimo/imitation/live_imitation.hpp>
#include <mobimo/imitation/mvnx_reader.hpp>
#include <mobimo/imitation/mxtp_udp.hpp>
#include <mobimo/imitation/trajectory_writer.hpp>

#include <csignal>
#include <filesystem>
#include <memory>
#include <optional>

namespace mobimo::cli {
namespace {

namespace im = mobimo::imitation;

struct ImitateOptions {
  std::string file;
  std::string robot = "models/nao.urdf";
  std::string config;
  std::string out;
  std::string report;
  std::string stream;
  std::string mapping;
  double unit = 0.0;
  std::string listen;
  int64_t frames = -1;
  double stall_ms = 200.0;
  double blend_s = 2.0;
  double timeout_s = 10.0;
  int calibrate_frames = 0;
  bool no_resume_blend = false;
  bool no_postprocess = false;
  bool faithful = false;
  bool frame_by_frame = false;
  double capture_point_rate = 0.25;
  bool no_keep_leg_height = false;
  bool no_retry = false;
  bool arm_branch_seeds = false;
  bool limit_arm_joint_speed = false;
  bool json = false;
};

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

std::string defaultConfigFor(const std::string& urdf) {
  const std::filesystem::path path(urdf);
  return (path.parent_path() / ".." / "config" / "robots" /
          (path.stem().string() + "_imitation.yaml"))
      .lexically_normal()
      .string();
}

std::unique_ptr<im::MocapReader> openRecording(const ImitateOptions& o) {
  const std::string ext = std::filesystem::path(o.file).extension().string();
  const bool bvh = ext == ".bvh" || ext == ".BVH";
  if (bvh && (!o.mapping.empty() || o.unit > 0.0)) {
    im::BvhOptions options;
    if (!o.mapping.empty()) options.mapping = im::loadBvhMapping(o.mapping);
    if (o.unit > 0.0) options.meters_per_unit = o.unit;
    return std::make_unique<im::BvhReader>(o.file, options);
  }
  return im::openMocapFile(o.file);
}

struct Outputs {
  std::unique_ptr<im::TrajectoryWriter> writer;
  std::unique_ptr<im::TrajectoryStreamer> streamer;
  void emit(double time, int64_t frame, const Eigen::VectorXd& q) {
    if (writer) writer->write(time, q);
    if (streamer) streamer->send(time, frame, q);
  }
};

void finish(const ImitateOptions& o, const std::string& title,
            const std::vector<im::FrameResult>& results, double rate, nlohmann::json extra,
            Outputs& outputs) {
  if (outputs.writer) outputs.writer->close();
  const im::ImitationSummary summary = im::summarize(results, rate);
  if (!o.report.empty()) im::writeImitationReport(o.report, title, results, summary);
  nlohmann::json out = im::toJson(summary);
  for (const auto& [key, value] : extra.items()) out[key] = value;
  if (o.json) {
    printJson(out);
  } else {
    std::cout << title << ": " << summary.frames << " frames at " << summary.rate_hz << " Hz, mean "
              << summary.mean_ms << " ms (p99 " << summary.p99_ms << ", max " << summary.max_ms
              << "), hand error " << summary.hand_err_cm << " cm, foot error "
              << summary.foot_err_cm << " cm, " << summary.unstable_frames << " unstable frames, "
              << summary.single_support_frames << " single-support frames\n";
  }
}

void runFile(const ImitateOptions& o, im::ImitationPipeline& pipeline, Outputs& outputs) {
  std::unique_ptr<im::MocapReader> reader = openRecording(o);
  const im::MocapMetadata& metadata = reader->metadata();
  im::MocapFrame frame;
  std::optional<im::MocapFrame> first;
  if (!metadata.reference()) {
    // no T-pose: calibrate on the first frame
    if (!reader->next(frame)) throw InputError(o.file + ": no frames");
    first = frame;
  }
  pipeline.start(metadata, first ? &*first : nullptr);
  std::vector<im::FrameResult> results;
  if (metadata.frame_count) results.reserve(static_cast<size_t>(*metadata.frame_count));
  const auto step = [&](const im::MocapFrame& f) {
    results.push_back(pipeline.process(f));
    outputs.emit(f.time, f.index, pipeline.configuration());
  };
  if (first) step(*first);
  while ((o.frames < 0 || static_cast<int64_t>(results.size()) < o.frames) && reader->next(frame))
    step(frame);
  if (results.empty()) throw InputError(o.file + ": no frames");
  finish(o, o.file, results, metadata.frame_rate, nlohmann::json::object(), outputs);
}

// Live: frames from the MXTP receiver through the shared loop (imitation/live_imitation.hpp);
// on a stall the last stable pose is held, after the blend time the robot blends to the stance.
void runLive(const ImitateOptions& o, im::ImitationPipeline& pipeline, Outputs& outputs) {
  namespace mx = im::mxtp;
  mx::ReceiverOptions receiver_options;
  const auto [host, port] = mx::parseEndpoint(o.listen);
  receiver_options.host = host;
  receiver_options.port = port;
  mx::Receiver receiver(receiver_options);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  im::LiveImitationOptions live;
  live.max_frames = o.frames;
  live.stall_ms = o.stall_ms;
  live.blend_s = o.blend_s;
  live.timeout_s = o.timeout_s;
  live.calibrate_frames = o.calibrate_frames;
  live.blend_on_resume = !o.no_resume_blend;
  im::LiveImitationResult result;
  try {
    result = im::runLiveImitation(
        receiver, pipeline, live,
        [&](const im::LiveOutput& out) { outputs.emit(out.time, out.index, *out.q); },
        [] { return g_stop != 0; });
  } catch (const im::MocapError& e) {
    throw InputError(o.listen + ": " + e.what());
  }
  for (const std::string& message : result.dropped_messages)
    std::cerr << "mobimo imitate: dropped frame: " << message << "\n";
  if (result.frames.empty()) throw InputError(o.listen + ": no frames imitated");
  const mx::MxtpStats& stats = result.stats;
  nlohmann::json extra = {{"packets", stats.packets},
                          {"lost", stats.lost},
                          {"reordered", stats.reordered},
                          {"duplicated", stats.duplicated},
                          {"malformed", stats.malformed},
                          {"stalls", result.stalls},
                          {"held_outputs", result.held_outputs},
                          {"blended_outputs", result.blended_outputs},
                          {"dropped_frames", result.dropped_frames},
                          {"calibration_frames", result.calibration_frames},
                          {"resumes", result.resumes},
                          {"resuming_outputs", result.resuming_outputs}};
  finish(o, o.listen, result.frames, result.rate_hz, extra, outputs);
}

}  // namespace

void addImitateCommand(CLI::App& app, Context& context) {
  CLI::App* imitate = app.add_subcommand(
      "imitate",
      "Whole-body imitation of a motion-capture recording (MVNX, BVH) or a live MXTP stream:\n"
      "posture mapping, DLS IK, CoM offset control, support-mode FSM and foot retargeting\n"
      "(seed Chapter 2); by default the CoM moves as an inverted pendulum on planted feet and a\n"
      "foot lifts only when the CoM and its capture point are over the other one (a walk stays\n"
      "up in a physics replay). Every emitted frame is checked for static stability.\n"
      "Example: mobimo imitate walk.bvh --out traj.csv --report report.html --json");
  auto o = std::make_shared<ImitateOptions>();
  imitate->add_option("FILE", o->file, "recording (.mvnx, .bvh)");
  imitate->add_option("--robot", o->robot, "URDF of the robot (SRDF beside it)")
      ->capture_default_str();
  imitate->add_option("--config", o->config,
                      "robot imitation config (default: config/robots/<robot>_imitation.yaml)");
  imitate->add_option("--out", o->out, "joint trajectory (.csv or .json)");
  imitate->add_option("--report", o->report, "HTML report with plots");
  imitate->add_option("--stream", o->stream, "send joint commands as JSON to udp://HOST:PORT");
  imitate->add_option("--mapping", o->mapping, "BVH mapping file (joint names to body parts)");
  imitate->add_option("--unit", o->unit, "BVH metres per file unit (default: detected)");
  imitate->add_option("--listen", o->listen, "receive MXTP on HOST:PORT (e.g. 127.0.0.1:9763)");
  imitate->add_option("--frames", o->frames, "stop after N frames");
  imitate->add_option("--stall-ms", o->stall_ms, "live: a stall starts after this gap [ms]")
      ->capture_default_str();
  imitate
      ->add_option("--blend", o->blend_s,
                   "live: hold the last stable pose this long, then blend to the stance over "
                   "the same time [s]")
      ->capture_default_str();
  imitate->add_option("--timeout", o->timeout_s, "live: give up after this long without data [s]")
      ->capture_default_str();
  imitate
      ->add_option("--calibrate-frames", o->calibrate_frames,
                   "live, stream without a T-pose: stand in the T-pose while the first N frames "
                   "arrive; the mean of them is the reference (0: the first frame)")
      ->capture_default_str();
  imitate->add_flag("--no-resume-blend", o->no_resume_blend,
                    "live: after a stall jump to the live pose instead of approaching it from "
                    "the held/blended pose at the end-effector speed limits");
  imitate->add_flag("--no-postprocess", o->no_postprocess,
                    "skip the post-processing of section 2.5 (for comparison)");
  imitate->add_flag("--faithful", o->faithful,
                    "the seed's variant: DLS (lambda 0.3) for the 5-D foot IK of the "
                    "stabilization and 30 DLS iterations only for the arms (no "
                    "Levenberg-Marquardt finish), mapped targets not clamped into the "
                    "reachable shells, no leg levelling, no retry of failing frames, no gentle "
                    "touch-down, single support only at offset 0/1, hand speed limit also while "
                    "the CoM shifts in double support, foot targets pushed apart along their "
                    "difference (see docs/imitation.md, Improvements)");
  imitate->add_flag("--frame-by-frame", o->frame_by_frame,
                    "improved variant with the seed's frame-by-frame offset control (Fig. 2.4 "
                    "velocity limit, Eq. 2.12 lean) instead of the default capture-point stepping: "
                    "smaller end-effector errors, but the feet slide against each other in double "
                    "support and a walk falls in the physics replay (see docs/imitation.md)");
  imitate
      ->add_option("--capture-point-rate", o->capture_point_rate,
                   "default stepping: the capture point converges at this multiple of the "
                   "pendulum's rate; <= 0.35 keeps a walking NAO's feet planted (it steps when "
                   "the human stands on one leg long enough), >= 0.5 steps with a walk and "
                   "falls in the replay")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& value) {
            try {
              if (std::stod(value) > 0.0) return std::string();
            } catch (const std::exception&) {
            }
            return "must be a number > 0, got '" + value + "'";
          },
          "> 0"));
  imitate->add_flag("--no-keep-leg-height", o->no_keep_leg_height,
                    "improved variant without the leg levelling (double-support feet height "
                    "follows the human's support foot at <= 5 cm/s; see docs/imitation.md)");
  imitate->add_flag("--no-retry", o->no_retry,
                    "improved variant without the retry of a failing frame from the last "
                    "stable legs (such frames are held)");
  imitate->add_flag("--arm-branch-seeds", o->arm_branch_seeds,
                    "when an arm's IK stops more than 5 mm from its target, also start it from "
                    "the 3 grid configurations whose hands lie nearest to the target and take "
                    "a better branch (CMU walk: hands 1.51 -> 1.48 cm, certified floor 1.44; the "
                    "switch is a jump in joint space unless --limit-arm-joint-speed is given)");
  imitate->add_flag("--limit-arm-joint-speed", o->limit_arm_joint_speed,
                    "arm joints move at most at their URDF velocity limits (a trajectory a servo "
                    "can follow; the hands then lag fast targets)");
  imitate->add_flag("--json", o->json, "print one JSON object");
  imitate->callback([o, &context] {
    if (o->file.empty() == o->listen.empty())
      throw InputError("imitate: give either a FILE or --listen HOST:PORT");
    const core::Model model = core::buildModelFromUrdfFile(o->robot);
    const core::SemanticDescription semantic = core::loadSemanticDescriptionFor(o->robot);
    const std::string config_path = o->config.empty() ? defaultConfigFor(o->robot) : o->config;
    const im::RobotImitationConfig config = im::loadRobotImitationConfig(config_path);
    im::ImitationParams params;
    if (o->faithful && o->frame_by_frame)
      throw InputError("imitate: --faithful and --frame-by-frame exclude each other");
    if (o->faithful) params = im::ImitationParams::faithful();
    if (o->frame_by_frame) params = im::ImitationParams::frameByFrame();
    params.capture_point_rate = o->capture_point_rate;
    params.postprocess = !o->no_postprocess;
    if (o->no_keep_leg_height) params.keep_leg_height = false;
    if (o->no_retry) params.retry_unstable = false;
    params.arm_branch_seeds = o->arm_branch_seeds;
    params.limit_arm_joint_speed = o->limit_arm_joint_speed;
    im::ImitationPipeline pipeline(model, semantic, config, params);
    Outputs outputs;
    if (!o->out.empty()) outputs.writer = std::make_unique<im::TrajectoryWriter>(o->out, model);
    if (!o->stream.empty())
      outputs.streamer = std::make_unique<im::TrajectoryStreamer>(o->stream, model);
    if (!o->file.empty())
      runFile(*o, pipeline, outputs);
    else
      runLive(*o, pipeline, outputs);
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_IMITATION
