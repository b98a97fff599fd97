// Whole runs of the pipeline (imitation_run.hpp).
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/imitation_run.hpp>

#include <algorithm>
#include <fstream>
#include <optional>

namespace mobimo::imitation {

RecordingRun imitateRecording(
    ImitationPipeline& pipeline, MocapReader& reader, std::int64_t max_frames,
    const std::function<void(double, std::int64_t, const Eigen::VectorXd&)>& emit) {
  const MocapMetadata& metadata = reader.metadata();
  MocapFrame frame;
  std::optional<MocapFrame> first;
  if (!metadata.reference()) {  // no T-pose: calibrate on the first frame
    if (!reader.next(frame)) throw ImitationError(metadata.source + ": no frames");
    first = frame;
  }
  pipeline.start(metadata, first ? &*first : nullptr);
  RecordingRun run;
  run.rate_hz = metadata.frame_rate;
  if (metadata.frame_count) {
    const auto n = static_cast<std::size_t>(*metadata.frame_count);
    run.frames.reserve(n);
    run.trajectory.q.reserve(n);
  }
  const auto step = [&](const MocapFrame& f) {
    run.frames.push_back(pipeline.process(f));
    run.trajectory.times.push_back(f.time);
    run.trajectory.q.push_back(pipeline.configuration());
    run.trajectory.support.push_back(run.frames.back().robot_support);
    if (emit) emit(f.time, f.index, pipeline.configuration());
  };
  if (first) step(*first);
  while ((max_frames < 0 || static_cast<std::int64_t>(run.frames.size()) < max_frames) &&
         reader.next(frame))
    step(frame);
  if (run.frames.empty()) throw ImitationError(metadata.source + ": no frames");
  return run;
}

ImitationSummary imitateWithoutJointSpeedLimit(const core::Model& model,
                                               const core::SemanticDescription& semantic,
                                               const RobotImitationConfig& config,
                                               const ImitationParams& params, MocapReader& reader,
                                               std::int64_t max_frames) {
  ImitationPipeline pipeline(model, semantic, config,
                             ImitationParams::withoutJointSpeedLimit(params));
  const RecordingRun run = imitateRecording(pipeline, reader, max_frames);
  return summarize(run.frames, run.rate_hz);
}

nlohmann::json speedLimitCostJson(const ImitationSummary& s) {
  return {{"hand_err_cm", s.hand_err_cm},
          {"foot_err_cm", s.foot_err_cm},
          {"joint_speed_violation_frames", s.joint_speed_violation_frames},
          {"max_joint_speed_ratio", s.max_joint_speed_ratio}};
}

nlohmann::json liveCountersJson(const LiveImitationResult& result) {
  const mxtp::MxtpStats& stats = result.stats;
  return {{"packets", stats.packets},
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
}

nlohmann::json naoqiTrajectory(const core::Model& model, const JointTrajectory& trajectory,
                               const std::vector<std::string>& excluded) {
  if (trajectory.q.empty()) throw ImitationError("NAOqi export: empty trajectory");
  // the first body of each variable is its leader; later ones are mimic joints
  std::vector<bool> seen(static_cast<std::size_t>(model.nq), false);
  nlohmann::json names = nlohmann::json::array(), angles = nlohmann::json::array(),
                 times = nlohmann::json::array();
  const double t0 = trajectory.times.front();
  const double first_step =
      trajectory.times.size() > 1 ? trajectory.times[1] - trajectory.times[0] : 1.0 / 30.0;
  nlohmann::json time_list = nlohmann::json::array();
  for (const double t : trajectory.times) time_list.push_back(t - t0 + first_step);
  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    const core::Body& body = model.bodies[b];
    const auto v = static_cast<std::size_t>(body.variable);
    const bool mimic = seen[v];
    seen[v] = true;
    if (mimic || std::find(excluded.begin(), excluded.end(), body.joint_name) != excluded.end())
      continue;
    nlohmann::json list = nlohmann::json::array();
    for (const Eigen::VectorXd& q : trajectory.q)
      list.push_back(body.multiplier * q[body.variable] + body.offset);
    names.push_back(body.joint_name);
    angles.push_back(std::move(list));
    times.push_back(time_list);
  }
  return {{"names", names}, {"angleLists", angles}, {"timeLists", times}, {"isAbsolute", true}};
}

void writeNaoqiTrajectory(const std::string& path, const core::Model& model,
                          const JointTrajectory& trajectory,
                          const std::vector<std::string>& excluded) {
  const nlohmann::json out = naoqiTrajectory(model, trajectory, excluded);
  std::ofstream file(path);
  if (!file) throw ImitationError(path + ": cannot write the NAOqi trajectory");
  file << out.dump() << '\n';
  file.close();
  if (!file) throw ImitationError(path + ": write error");
}

}  // namespace mobimo::imitation
