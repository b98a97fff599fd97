// Reading MVNX recordings with the shared imitation reader.
#include <mobimo/imitation/mvnx_reader.hpp>
#include <mobimo/motor/motion_mapping.hpp>

namespace mobimo::motor {

UpperBodyRecording loadUpperBodyRecording(const std::string& path, Side side) {
  imitation::MvnxOptions options;
  options.read_joint_angles = false;  // the mapping uses segment orientations
  imitation::MvnxReader reader(path, options);
  const imitation::MocapMetadata& meta = reader.metadata();
  std::array<int, kBodySegmentCount> index{};
  for (int s = 0; s < kBodySegmentCount; ++s) {
    const std::string name = mvnSegmentName(static_cast<BodySegment>(s), side);
    const std::optional<int> i = meta.segmentIndex(name);
    if (!i) throw imitation::MocapError(path + ": no segment " + name);
    index[static_cast<size_t>(s)] = *i;
  }
  UpperBodyRecording recording;
  recording.source = path;
  recording.side = side;
  recording.frame_rate = meta.frame_rate;
  if (!(recording.frame_rate > 0.0)) throw imitation::MocapError(path + ": no frame rate");
  const imitation::MocapFrame* reference = meta.reference();
  if (!reference) reference = meta.calibrationFrame("identity");
  if (!reference) throw imitation::MocapError(path + ": no tpose calibration frame");
  auto take = [&](const imitation::MocapFrame& frame) {
    BodySegmentPoses poses;
    for (int s = 0; s < kBodySegmentCount; ++s) {
      const auto& source = frame.segments.at(static_cast<size_t>(index[static_cast<size_t>(s)]));
      poses[static_cast<size_t>(s)].position = source.position;
      poses[static_cast<size_t>(s)].orientation = source.orientation;
    }
    return poses;
  };
  recording.tpose = take(*reference);
  if (meta.frame_count) recording.frames.reserve(static_cast<size_t>(*meta.frame_count));
  imitation::MocapFrame frame;
  while (reader.next(frame)) recording.frames.push_back(take(frame));
  if (recording.frames.size() < 2)
    throw imitation::MocapError(path + ": fewer than 2 normal frames");
  return recording;
}

}  // namespace mobimo::motor

#include <mobimo/motor/study.hpp>

#include <chrono>
#include <ctime>

namespace mobimo::motor {

TrialWeights learnRecordingFile(const std::string& path, Side side,
                                const WeightLearningParams& params) {
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const UpperBodyRecording recording = loadUpperBodyRecording(path, side);
  const UpperBodyModel model = buildUpperBodyModel(dimensionsFromTpose(recording), side);
  const MappedMotion motion = mapRecording(model, recording);
  TrackingController controller(model, motion);
  const WeightLearningResult learned = learnJointWeights(controller, params);
  TrialWeights trial;
  trial.file = path;
  trial.subject = subjectOfFile(path);
  trial.weights = learned.weights;
  trial.tracking_error_m = learned.tracking_error_m;
  trial.joint_rmse_rad = learned.joint_rmse_rad;
  trial.iterations = learned.iterations;
  trial.learned = learned;
  trial.runtime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  trial.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return trial;
}

}  // namespace mobimo::motor
