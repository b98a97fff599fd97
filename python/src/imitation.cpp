// mobimo.imitation: motion-capture readers (MVNX, BVH), the live MXTP receiver, the whole-body
// imitation pipeline frame by frame, and whole recordings or streams imitated in one call.
#include "bindings.hpp"

#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/imitation_json.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/imitation_run.hpp>
#include <mobimo/imitation/live_imitation.hpp>
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/mxtp_udp.hpp>

#include <filesystem>

namespace mobimo::python {

namespace {

namespace im = mobimo::imitation;

// A recording read one frame at a time.
struct Recording {
  explicit Recording(const std::string& path) : reader(im::openMocapFile(path)) {}
  std::unique_ptr<im::MocapReader> reader;
};

std::optional<im::MocapFrame> nextFrame(Recording& r) {
  im::MocapFrame frame;
  if (!r.reader->next(frame)) return std::nullopt;
  return frame;
}

im::MocapFrame iterateFrame(Recording& r) {
  im::MocapFrame frame;
  if (!r.reader->next(frame)) throw py::stop_iteration();
  return frame;
}

Eigen::MatrixX3d positionsOf(const im::MocapFrame& f) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(f.segments.size()), 3);
  for (std::size_t i = 0; i < f.segments.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = f.segments[i].position.transpose();
  return out;
}

Eigen::MatrixX4d orientationsOf(const im::MocapFrame& f) {
  Eigen::MatrixX4d out(static_cast<Eigen::Index>(f.segments.size()), 4);
  for (std::size_t i = 0; i < f.segments.size(); ++i) {
    const Eigen::Quaterniond& o = f.segments[i].orientation;
    out.row(static_cast<Eigen::Index>(i)) << o.w(), o.x(), o.y(), o.z();
  }
  return out;
}

im::ImitationParams paramsFor(const std::string& variant) {
  if (variant == "improved") return {};
  if (variant == "frame_by_frame") return im::ImitationParams::frameByFrame();
  if (variant == "faithful") return im::ImitationParams::faithful();
  throw std::invalid_argument("variant must be 'improved', 'frame_by_frame' or 'faithful', not '" +
                              variant + "'");
}

// config/robots/<robot>_imitation.yaml beside the robot's folder, as `mobimo imitate` finds it.
std::string defaultConfigFor(const std::string& urdf) {
  const std::filesystem::path path(urdf);
  return (path.parent_path() / ".." / "config" / "robots" /
          (path.stem().string() + "_imitation.yaml"))
      .lexically_normal()
      .string();
}

// The pipeline with the robot description and configuration it refers to.
struct Pipeline {
  Pipeline(const std::string& robot, const std::string& config_path, const std::string& variant,
           bool postprocess, double capture_point_rate)
      : model(core::buildModelFromUrdfFile(robot)),
        semantic(core::loadSemanticDescriptionFor(robot)),
        config(im::loadRobotImitationConfig(config_path.empty() ? defaultConfigFor(robot)
                                                                : config_path)),
        pipeline(model, semantic, config, [&] {
          im::ImitationParams p = paramsFor(variant);
          p.postprocess = postprocess;
          p.capture_point_rate = capture_point_rate;
          return p;
        }()) {}
  core::Model model;
  core::SemanticDescription semantic;
  im::RobotImitationConfig config;
  im::ImitationPipeline pipeline;
};

// The outcome of a whole recording or stream: the `mobimo imitate --json` object and the
// emitted trajectory.
struct ImitationRun {
  py::object summary;    // dict, the CLI's JSON
  Eigen::VectorXd time;  // [s] per emitted configuration
  Eigen::MatrixXd q;     // emitted configurations x nq
  std::vector<im::FrameResult> frames;
};

Eigen::MatrixXd stack(const std::vector<Eigen::VectorXd>& rows, int nq) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), nq);
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = rows[i];
  return out;
}

// As `mobimo imitate FILE`: calibrated on the T-pose (or the first frame when there is none).
ImitationRun imitateFile(Pipeline& p, const std::string& path, long max_frames) {
  im::RecordingRun recording;
  {
    py::gil_scoped_release release;
    const std::unique_ptr<im::MocapReader> reader = im::openMocapFile(path);
    recording = im::imitateRecording(p.pipeline, *reader, max_frames);
  }
  const std::vector<double>& times = recording.trajectory.times;
  ImitationRun run;
  run.summary = toPython(im::toJson(im::summarize(recording.frames, recording.rate_hz)));
  run.time =
      Eigen::Map<const Eigen::VectorXd>(times.data(), static_cast<Eigen::Index>(times.size()));
  run.q = stack(recording.trajectory.q, p.model.nq);
  run.frames = std::move(recording.frames);
  return run;
}

// As `mobimo imitate --listen`: frames from the receiver until max_frames, the timeout or the end
// of the stream; stalls held and blended.
ImitationRun imitateLive(Pipeline& p, im::mxtp::Receiver& receiver, long max_frames,
                         double timeout_s, double stall_ms, double blend_s, int calibrate_frames) {
  im::LiveImitationOptions options;
  options.max_frames = max_frames;
  options.timeout_s = timeout_s;
  options.stall_ms = stall_ms;
  options.blend_s = blend_s;
  options.calibrate_frames = calibrate_frames;
  std::vector<Eigen::VectorXd> qs;
  std::vector<double> times;
  im::LiveImitationResult result;
  {
    py::gil_scoped_release release;
    result = im::runLiveImitation(receiver, p.pipeline, options, [&](const im::LiveOutput& out) {
      qs.push_back(*out.q);
      times.push_back(out.time);
    });
  }
  if (result.frames.empty()) throw std::runtime_error("no frames imitated");
  nlohmann::json summary = im::toJson(im::summarize(result.frames, result.rate_hz));
  summary.update(im::liveCountersJson(result));  // as `mobimo imitate --listen` prints them
  ImitationRun run;
  run.summary = toPython(summary);
  run.time =
      Eigen::Map<const Eigen::VectorXd>(times.data(), static_cast<Eigen::Index>(times.size()));
  run.q = stack(qs, p.model.nq);
  run.frames = std::move(result.frames);
  return run;
}

void start(Pipeline& p, const im::MocapMetadata& metadata,
           const std::optional<im::MocapFrame>& fallback) {
  p.pipeline.start(metadata, fallback ? &*fallback : nullptr);
}

im::FrameResult process(Pipeline& p, const im::MocapFrame& frame, double dt) {
  if (!p.pipeline.started()) throw std::logic_error("Pipeline.process: call start(metadata) first");
  return p.pipeline.process(frame, dt);
}

Eigen::Vector4d limbArray(const std::array<double, im::kLimbCount>& values) {
  static_assert(im::kLimbCount == 4);
  return {values[0], values[1], values[2], values[3]};
}

}  // namespace

void bindImitation(py::module_& m) {
  m.doc() =
      "Whole-body imitation on the NAO (seed Chapter 2): MVNX/BVH readers, the MXTP "
      "receiver, the pipeline frame by frame, and imitate_file / imitate_live (the "
      "`mobimo imitate` JSON). Whole recordings release the GIL.";
  py::class_<im::MocapFrame>(m, "MocapFrame")
      .def_readonly("time", &im::MocapFrame::time)
      .def_readonly("index", &im::MocapFrame::index)
      .def_readonly("type", &im::MocapFrame::type)
      .def_property_readonly("positions", &positionsOf,
                             "Segment origins [m], world Z-up: segments x 3.")
      .def_property_readonly("orientations", &orientationsOf,
                             "Segment -> world unit quaternions (w, x, y, z): segments x 4.")
      .def_readonly("joint_angles", &im::MocapFrame::joint_angles)
      .def_readonly("center_of_mass", &im::MocapFrame::center_of_mass);

  py::class_<im::MocapMetadata>(m, "MocapMetadata")
      .def_property_readonly(
          "format",
          [](const im::MocapMetadata& d) { return std::string(im::formatName(d.format)); })
      .def_readonly("source", &im::MocapMetadata::source)
      .def_readonly("version", &im::MocapMetadata::version)
      .def_readonly("frame_rate", &im::MocapMetadata::frame_rate)
      .def_readonly("configuration", &im::MocapMetadata::configuration)
      .def_readonly("segment_names", &im::MocapMetadata::segment_names)
      .def_readonly("segment_parents", &im::MocapMetadata::segment_parents)
      .def_readonly("joint_names", &im::MocapMetadata::joint_names)
      .def_readonly("frame_count", &im::MocapMetadata::frame_count)
      .def_readonly("calibration", &im::MocapMetadata::calibration,
                    "Calibration frames (tpose, identity, rest, ...) in file order.")
      .def_property_readonly("upper_body_only", &im::MocapMetadata::upperBodyOnly);

  py::class_<Recording>(m, "Recording",
                        "A recording (.mvnx, .bvh) read one frame at a time; iterable.")
      .def(py::init<const std::string&>(), py::arg("path"),
           "MocapError naming the file and line on bad input.")
      .def_property_readonly(
          "metadata",
          [](const Recording& r) -> const im::MocapMetadata& { return r.reader->metadata(); },
          py::return_value_policy::reference_internal)
      .def("next", &nextFrame, "The next normal frame, or None at the end.")
      .def("__iter__", [](Recording& r) -> Recording& { return r; })
      .def("__next__", &iterateFrame);

  py::class_<im::FrameResult>(m, "FrameResult")
      .def_readonly("time", &im::FrameResult::time)
      .def_readonly("index", &im::FrameResult::index)
      .def_property_readonly(
          "human_support",
          [](const im::FrameResult& r) { return im::supportModeName(r.human_support); })
      .def_property_readonly(
          "robot_support",
          [](const im::FrameResult& r) { return im::supportModeName(r.robot_support); })
      .def_readonly("human_offset", &im::FrameResult::human_offset)
      .def_readonly("robot_offset", &im::FrameResult::robot_offset)
      .def_readonly("achieved_offset", &im::FrameResult::achieved_offset)
      .def_property_readonly(
          "error", [](const im::FrameResult& r) { return limbArray(r.error); },
          "|generated - mapped| end-effector position [m] per limb.")
      .def_property_readonly("reachable_error",
                             [](const im::FrameResult& r) { return limbArray(r.reachable_error); })
      .def_readonly("ik_iterations", &im::FrameResult::ik_iterations)
      .def_readonly("mapping_ms", &im::FrameResult::mapping_ms)
      .def_readonly("joint_speed_ratio", &im::FrameResult::joint_speed_ratio);

  py::class_<ImitationRun>(m, "ImitationRun")
      .def_readonly("summary", &ImitationRun::summary, "The `mobimo imitate --json` object.")
      .def_readonly("time", &ImitationRun::time, "[s] per emitted configuration.")
      .def_readonly("q", &ImitationRun::q, "Emitted configurations x nq.")
      .def_readonly("frames", &ImitationRun::frames, "FrameResult per imitated frame.");

  py::class_<im::mxtp::Receiver>(m, "Receiver", "The Xsens MXTP UDP stream (non-blocking).")
      .def(py::init([](const std::string& host, int port) {
             if (port < 0 || port > 65535) throw std::invalid_argument("port must be 0..65535");
             im::mxtp::ReceiverOptions o;
             o.host = host;
             o.port = static_cast<std::uint16_t>(port);
             return std::make_unique<im::mxtp::Receiver>(o);
           }),
           py::arg("host") = "127.0.0.1", py::arg("port") = 0, "port 0: any free port.")
      .def_property_readonly("port", &im::mxtp::Receiver::port);
  py::class_<Pipeline>(
      m, "Pipeline",
      "The imitation pipeline on a robot: variant 'improved' (capture-point stepping), "
      "'frame_by_frame' (the seed's offset control with the improvements) or 'faithful' (the "
      "seed's). config '': config/robots/<robot>_imitation.yaml. One per thread.")
      .def(py::init<const std::string&, const std::string&, const std::string&, bool, double>(),
           py::arg("robot") = "models/nao.urdf", py::arg("config") = "",
           py::arg("variant") = "improved", py::arg("postprocess") = true,
           py::arg("capture_point_rate") = 0.25)
      .def("start", &start, py::arg("metadata"), py::arg("fallback_reference") = std::nullopt,
           "Calibrate on the metadata's reference (T-pose, BVH rest), else on fallback_reference.")
      .def("process", &process, py::arg("frame"), py::arg("dt") = 0.0,
           "One frame: the FrameResult; the configuration in .configuration.")
      .def_property_readonly(
          "configuration",
          [](const Pipeline& p) -> const Eigen::VectorXd& { return p.pipeline.configuration(); },
          py::return_value_policy::copy, "Configuration after the last frame (dim nq).")
      .def_property_readonly("variable_names",
                             [](const Pipeline& p) { return p.model.variable_names; })
      .def("imitate_file", &imitateFile, py::arg("path"), py::arg("frames") = -1,
           "A whole recording as `mobimo imitate FILE --json`: ImitationRun.")
      .def("imitate_live", &imitateLive, py::arg("receiver"), py::arg("frames") = -1,
           py::arg("timeout") = 10.0, py::arg("stall_ms") = 200.0, py::arg("blend") = 2.0,
           py::arg("calibrate_frames") = 0,
           "A live MXTP stream as `mobimo imitate --listen --json`: ImitationRun.");
}

}  // namespace mobimo::python
