#pragma once
// Whole runs of the pipeline as the commands do them: a recording frame by frame
// (`mobimo imitate FILE`), the live counters as JSON, and the export of a trajectory for NAO
// users in the form ALMotion.angleInterpolation takes.
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/live_imitation.hpp>
#include <mobimo/imitation/physics_replay.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mobimo::imitation {

/// The result of imitateRecording().
struct RecordingRun {
  std::vector<FrameResult> frames;
  JointTrajectory trajectory;  ///< the emitted configurations, times and robot support modes
  double rate_hz = 0.0;        ///< the recording's frame rate
};

/// Every frame of `reader` (at most `max_frames` when >= 0) through `pipeline`: started on the
/// recording's reference posture, else calibrated on its first frame. `emit` gets each output.
/// Throws ImitationError when the recording has no frame.
RecordingRun imitateRecording(ImitationPipeline& pipeline, MocapReader& reader,
                              std::int64_t max_frames = -1,
                              const std::function<void(double time, std::int64_t frame,
                                                       const Eigen::VectorXd& q)>& emit = {});

/// What the joint speed limit costs: the summary of the same recording imitated with `params`
/// but without limit_joint_speed (a second pipeline; `reader` fresh at its start).
ImitationSummary imitateWithoutJointSpeedLimit(const core::Model& model,
                                               const core::SemanticDescription& semantic,
                                               const RobotImitationConfig& config,
                                               const ImitationParams& params, MocapReader& reader,
                                               std::int64_t max_frames = -1);
/// {hand_err_cm, foot_err_cm, joint_speed_violation_frames, max_joint_speed_ratio} of it.
nlohmann::json speedLimitCostJson(const ImitationSummary& without_limit);

/// The live loop's counters: {packets, lost, reordered, duplicated, malformed, stalls,
/// held_outputs, blended_outputs, dropped_frames, calibration_frames, resumes, resuming_outputs}.
nlohmann::json liveCountersJson(const LiveImitationResult& result);

/// The trajectory for `ALMotion.angleInterpolation(names, angleLists, timeLists, True)`:
/// {"names": [...], "angleLists": [[rad, ...] per joint], "timeLists": [[s, ...] per joint],
///  "isAbsolute": true}. Joints: every moving URDF joint that is not a mimic joint and not in
/// `excluded` (e.g. the joints the imitation config locks). Times start one frame after 0 (the
/// robot needs time to reach the first pose) and increase strictly, as NAOqi requires.
nlohmann::json naoqiTrajectory(const core::Model& model, const JointTrajectory& trajectory,
                               const std::vector<std::string>& excluded = {});
/// Writes naoqiTrajectory() to `path`; throws ImitationError when it cannot be written.
void writeNaoqiTrajectory(const std::string& path, const core::Model& model,
                          const JointTrajectory& trajectory,
                          const std::vector<std::string>& excluded = {});

}  // namespace mobimo::imitation
