// Synthetic pouring-task cohorts written as MVNX files.
#include <mobimo/motor/synthetic_cohort.hpp>

#include <mobimo/motor/tracking_controller.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <stdexcept>

namespace mobimo::motor {
namespace {

constexpr double kPi = std::numbers::pi;

// minimum-jerk blend 0 -> 1 between t0 and t1
double minimumJerk(double t, double t0, double t1) {
  if (t <= t0) return 0.0;
  if (t >= t1) return 1.0;
  const double s = (t - t0) / (t1 - t0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// seated start posture with the glass in front of the body (model order)
Eigen::VectorXd startPosture() {
  Eigen::VectorXd q(kUpperBodyDof);
  q << 0.0, 0.08, 0.0, 0.06, 0.0, 0.05, 0.0, 0.04,  // spine
      0.0, 0.0,                                     // c7
      0.6, -1.25, 0.2,                              // shoulder pitch/roll, upper-arm roll
      1.3, 0.0, 0.3,                                // elbow yaw/pitch, forearm roll
      0.0, 0.1, 0.0;                                // wrist
  return q;
}

Eigen::VectorXd restingArm() {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(kUpperBodyDof);
  q[10] = 0.1;
  q[11] = -1.45;
  q[13] = 0.3;
  return q;
}

BodyDimensions mirrored(const BodyDimensions& d) {
  BodyDimensions m = d;
  for (int s = static_cast<int>(BodySegment::Shoulder); s < kBodySegmentCount; ++s)
    m.offsets[static_cast<size_t>(s)].y() *= -1.0;
  return m;
}

}  // namespace

std::string_view profileName(WeightProfile profile) {
  return profile == WeightProfile::Proximal ? "proximal" : "distributed";
}

std::optional<WeightProfile> profileFromName(std::string_view name) {
  if (name == "proximal") return WeightProfile::Proximal;
  if (name == "distributed") return WeightProfile::Distributed;
  return std::nullopt;
}

Eigen::VectorXd profileWeights(WeightProfile profile) {
  Eigen::VectorXd w(kUpperBodyDof);
  w.head(kSpineDof).setConstant(0.4);
  if (profile == WeightProfile::Proximal)
    w.tail(kArmDof) << 1.4, 1.4, 2.2, 1.9, 2.0, 1.2, 1.0, 0.8, 0.5, 0.5, 0.5;
  else
    w.tail(kArmDof).setConstant(1.0);
  return w;
}

Eigen::MatrixXd synthesizeTrial(const UpperBodyModel& model, const Eigen::VectorXd& weights,
                                double duration_s, double frame_rate, double motor_noise_rad,
                                std::uint64_t seed) {
  if (!(duration_s > 0.0) || !(frame_rate > 0.0) || weights.size() != kUpperBodyDof)
    throw std::invalid_argument("synthesizeTrial: invalid duration, rate or weights");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double mirror = model.side == Side::Left ? 1.0 : -1.0;
  const int n = static_cast<int>(std::lround(duration_s * frame_rate)) + 1;
  MappedMotion reference;
  reference.dt = 1.0 / frame_rate;
  reference.q.setZero(kUpperBodyDof, n);
  Eigen::VectorXd q0 = startPosture();
  for (int j = 0; j < kUpperBodyDof; ++j) q0[j] += 0.05 * normal(rng);
  reference.q.col(0) = q0;
  // the task: transfer towards the midline, pour (tilt about forward), tilt back
  core::ChainData data(model.chain);
  const core::Transform start = core::chainForwardKinematics(model.chain, data, q0);
  const double amplitude = 0.85 + 0.3 * uniform(rng);
  const Eigen::Vector3d transfer = amplitude * Eigen::Vector3d(0.06, -mirror * 0.18, 0.05);
  const double tilt = -mirror * (0.9 + 0.4 * uniform(rng));
  const double T = duration_s;
  reference.hand.resize(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t = k / frame_rate;
    const double s1 = minimumJerk(t, 0.0, 0.4 * T);
    const double s2 = minimumJerk(t, 0.45 * T, 0.65 * T) - minimumJerk(t, 0.75 * T, 0.95 * T);
    core::Transform x;
    x.translation = start.translation + s1 * transfer;
    x.rotation =
        Eigen::AngleAxisd(s2 * tilt, Eigen::Vector3d::UnitX()).toRotationMatrix() * start.rotation;
    reference.hand[static_cast<size_t>(k)] = x;
  }
  reference.hand_velocity.setZero(6, n);
  for (int k = 1; k < n; ++k) {
    const auto& a = reference.hand[static_cast<size_t>(k)];
    const auto& b = reference.hand[static_cast<size_t>(k - 1)];
    reference.hand_velocity.col(k).head<3>() = (a.translation - b.translation) * frame_rate;
    reference.hand_velocity.col(k).tail<3>() =
        core::rotationError(a.rotation, b.rotation) * frame_rate;
  }
  TrackingController controller(model, reference);
  Eigen::MatrixXd q = controller.run(weights);
  // smooth motor noise: three low-frequency sinusoids per joint, zero at t = 0
  for (int j = 0; j < kUpperBodyDof; ++j) {
    for (int c = 0; c < 3; ++c) {
      const double f = 0.2 + 0.8 * uniform(rng), phase = 2.0 * kPi * uniform(rng);
      const double a = motor_noise_rad * normal(rng) / std::sqrt(3.0);
      for (int k = 0; k < n; ++k)
        q(j, k) += a * (std::sin(2.0 * kPi * f * k / frame_rate + phase) - std::sin(phase));
    }
  }
  return q;
}

MvnxDocument recordingDocument(const UpperBodyModel& model, const Eigen::MatrixXd& q,
                               double frame_rate, bool joint_angles) {
  if (q.rows() != kUpperBodyDof) throw std::invalid_argument("recordingDocument: q needs 19 rows");
  MvnxDocument doc = mvnDocumentSkeleton(frame_rate);
  const Side other_side = model.side == Side::Left ? Side::Right : Side::Left;
  const UpperBodyModel other = buildUpperBodyModel(mirrored(model.dimensions), other_side);
  core::ChainData data(model.chain), other_data(other.chain);
  core::Transform hip;
  hip.translation = {0.0, 0.0, 0.95};
  auto index = [&](const std::string& name) {
    for (size_t i = 0; i < doc.segment_names.size(); ++i)
      if (doc.segment_names[i] == name) return i;
    throw std::logic_error("recordingDocument: no segment " + name);
  };
  auto frame = [&](const Eigen::VectorXd& qa, const Eigen::VectorXd& qb) {
    MvnxFramePoses poses(doc.segment_names.size());
    const BodySegmentPoses a = segmentPoses(model, data, hip, qa);
    const BodySegmentPoses b = segmentPoses(other, other_data, hip, qb);
    for (int s = 0; s < kBodySegmentCount; ++s) {
      poses[index(mvnSegmentName(static_cast<BodySegment>(s), model.side))] =
          a[static_cast<size_t>(s)];
      if (s >= static_cast<int>(BodySegment::Shoulder))
        poses[index(mvnSegmentName(static_cast<BodySegment>(s), other_side))] =
            b[static_cast<size_t>(s)];
    }
    // neck and head ride on T8, the legs on the pelvis
    const SegmentPose& t8 = a[static_cast<size_t>(BodySegment::T8)];
    const SegmentPose& pelvis = a[0];
    auto attach = [](const SegmentPose& parent, const Eigen::Vector3d& offset) {
      return SegmentPose{parent.position + parent.orientation * offset, parent.orientation};
    };
    poses[5] = attach(t8, {0.0, 0.0, 0.12});
    poses[6] = attach(poses[5], {0.0, 0.0, 0.09});
    for (int leg = 0; leg < 2; ++leg) {
      const double y = leg == 0 ? -0.09 : 0.09;
      const size_t first = leg == 0 ? 15 : 19;
      poses[first] = attach(pelvis, {0.0, y, 0.0});
      poses[first + 1] = attach(poses[first], {0.0, 0.0, -0.42});
      poses[first + 2] = attach(poses[first + 1], {0.0, 0.0, -0.42});
      poses[first + 3] = attach(poses[first + 2], {0.15, 0.0, -0.08});
    }
    return poses;
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(kUpperBodyDof);
  doc.identity_pose = frame(zero, zero);
  doc.tpose = doc.identity_pose;
  Eigen::VectorXd rest = restingArm();
  doc.frames.reserve(static_cast<size_t>(q.cols()));
  for (int k = 0; k < q.cols(); ++k) {
    rest.head(kSpineDof) = q.col(k).head(kSpineDof);
    doc.frames.push_back(frame(q.col(k), rest));
    if (!joint_angles) continue;
    const MvnxFramePoses& poses = doc.frames.back();
    std::vector<double> angles;
    angles.reserve(3 * doc.joint_names.size());
    for (size_t c = 1; c < poses.size(); ++c) {
      const auto p = static_cast<size_t>(doc.segment_parents[c]);
      const Eigen::Matrix3d r =
          (poses[p].orientation.conjugate() * poses[c].orientation).toRotationMatrix();
      const Eigen::Vector3d zxy = r.eulerAngles(2, 0, 1);  // MVN's ZXY sequence
      angles.push_back(zxy[1] * 180.0 / kPi);
      angles.push_back(zxy[2] * 180.0 / kPi);
      angles.push_back(zxy[0] * 180.0 / kPi);
    }
    doc.joint_angles_deg.push_back(std::move(angles));
  }
  return doc;
}

std::vector<SyntheticTrial> writeSyntheticCohort(const SyntheticCohortParams& params,
                                                 const std::string& directory) {
  if (params.subjects < 1 || params.trials < 1)
    throw std::invalid_argument("writeSyntheticCohort: subjects and trials must be >= 1");
  std::filesystem::create_directories(directory);
  const std::string prefix =
      params.prefix.empty() ? std::string(profileName(params.profile)) : params.prefix;
  std::mt19937_64 rng(mix(params.seed, static_cast<std::uint64_t>(params.profile) + 17));
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::VectorXd base = profileWeights(params.profile);
  std::vector<SyntheticTrial> trials;
  std::ofstream truth(directory + "/truth.csv");
  truth << "file,subject,trial";
  for (const auto& name : upperBodyJointNames()) truth << "," << name;
  truth << "\n";
  for (int s = 1; s <= params.subjects; ++s) {
    BodyDimensions dims =
        BodyDimensions::standard(params.side).scaled(1.0 + params.body_size_sd * normal(rng));
    dims.hand_length = 0.35 * dims.offsets[static_cast<size_t>(BodySegment::Hand)].norm();
    const UpperBodyModel model = buildUpperBodyModel(dims, params.side);
    Eigen::VectorXd subject_log(kUpperBodyDof);
    for (int j = 0; j < kUpperBodyDof; ++j) subject_log[j] = params.subject_weight_sd * normal(rng);
    char id[32];
    std::snprintf(id, sizeof id, "S%02d", s);
    for (int t = 1; t <= params.trials; ++t) {
      SyntheticTrial trial;
      trial.subject = prefix + "-" + id;
      trial.trial = t;
      trial.dimensions = dims;
      trial.weights.resize(kUpperBodyDof);
      for (int j = 0; j < kUpperBodyDof; ++j)
        trial.weights[j] =
            base[j] * std::exp(subject_log[j] + params.trial_weight_sd * normal(rng));
      const std::uint64_t seed =
          mix(mix(params.seed, static_cast<std::uint64_t>(s)),
              static_cast<std::uint64_t>(t) + 1000 * (params.profile == WeightProfile::Proximal));
      trial.q = synthesizeTrial(model, trial.weights, params.duration_s, params.frame_rate,
                                params.motor_noise_rad, seed);
      MvnxDocument doc =
          recordingDocument(model, trial.q, params.frame_rate, params.write_joint_angles);
      doc.label = trial.subject;
      doc.comment = "mobimo synthetic " + std::string(profileName(params.profile)) + " trial";
      char name[64];
      std::snprintf(name, sizeof name, "_T%02d.mvnx", t);
      trial.path = directory + "/" + trial.subject + name;
      writeMvnx(trial.path, doc);
      truth << std::filesystem::path(trial.path).filename().string() << "," << trial.subject << ","
            << t;
      for (int j = 0; j < kUpperBodyDof; ++j) truth << "," << trial.weights[j];
      truth << "\n";
      trials.push_back(std::move(trial));
    }
  }
  return trials;
}

}  // namespace mobimo::motor
