// Mapping recorded segment orientations onto the 19-DOF model (seed Section 3.2.2).
#include <mobimo/motor/motion_mapping.hpp>

#include <mobimo/core/se3.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mobimo::motor {
namespace {

constexpr double kPi = std::numbers::pi;

struct GroupSpec {
  int first_joint;          // model index of the first angle
  int kept;                 // 2 or 3 angles kept
  std::array<int, 3> axes;  // coordinate axes of the full 3-angle sequence
  bool proper;              // axes[0] == axes[2]
};

GroupSpec groupSpec(BodySegment segment) {
  switch (segment) {
    case BodySegment::L5:
      return {0, 2, {0, 1, 2}, false};
    case BodySegment::L3:
      return {2, 2, {0, 1, 2}, false};
    case BodySegment::T12:
      return {4, 2, {0, 1, 2}, false};
    case BodySegment::T8:
      return {6, 2, {0, 1, 2}, false};
    case BodySegment::Shoulder:
      return {8, 2, {0, 2, 1}, false};
    case BodySegment::UpperArm:
      return {10, 3, {1, 0, 1}, true};
    case BodySegment::ForeArm:
      return {13, 3, {0, 2, 1}, false};
    case BodySegment::Hand:
      return {16, 3, {2, 0, 1}, false};
    case BodySegment::Pelvis:
      break;
  }
  throw std::invalid_argument("decomposeJointRotation: the pelvis has no joint");
}

Eigen::Matrix3d axisRotation(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

// parity of a permutation of (0, 1, 2): +1 for cyclic order
double parity(int i, int j, int k) {
  return ((i == 0 && j == 1 && k == 2) || (i == 1 && j == 2 && k == 0) ||
          (i == 2 && j == 0 && k == 1))
             ? 1.0
             : -1.0;
}

double wrapNear(double angle, double reference) {
  return angle + 2.0 * kPi * std::round((reference - angle) / (2.0 * kPi));
}

// both Euler solutions (a, b, c) of R = R_i(a) R_j(b) R_k(c), positive coordinate axes
std::array<Eigen::Vector3d, 2> eulerSolutions(const Eigen::Matrix3d& r,
                                              const std::array<int, 3>& axes, bool proper) {
  const int i = axes[0], j = axes[1];
  const int k = 3 - i - j;
  const double e = parity(i, j, k);
  Eigen::Vector3d s;
  if (proper) {
    const double b = std::acos(std::clamp(r(i, i), -1.0, 1.0));
    if (std::sin(b) < 1e-9) {  // gimbal lock: put the whole rotation into a
      const double a = std::atan2(r(k, j) * e, r(j, j));
      s = {a, b, 0.0};
    } else {
      s = {std::atan2(r(j, i), -e * r(k, i)), b, std::atan2(r(i, j), e * r(i, k))};
    }
    return {s, Eigen::Vector3d(s[0] + kPi, -s[1], s[2] + kPi)};
  }
  const int kk = axes[2];
  const double et = parity(i, j, kk);
  const double b = std::asin(std::clamp(et * r(i, kk), -1.0, 1.0));
  if (std::cos(b) < 1e-9) {
    const double a = std::atan2(et * r(kk, j), r(j, j));
    s = {a, b, 0.0};
  } else {
    s = {std::atan2(-et * r(j, kk), r(kk, kk)), b, std::atan2(-et * r(i, j), r(i, i))};
  }
  return {s, Eigen::Vector3d(s[0] + kPi, kPi - s[1], s[2] + kPi)};
}

}  // namespace

Eigen::Matrix3d decomposeJointRotation(const UpperBodyModel& model, BodySegment segment,
                                       const Eigen::Matrix3d& relative,
                                       const Eigen::Ref<const Eigen::VectorXd>& reference,
                                       Eigen::Ref<Eigen::VectorXd> q) {
  const GroupSpec g = groupSpec(segment);
  const auto solutions = eulerSolutions(relative, g.axes, g.proper);
  double best_cost = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& phi : solutions) {
    Eigen::Vector3d theta;
    double cost = 0.0;
    for (int a = 0; a < 3; ++a) {
      if (a < g.kept) {
        const auto joint = static_cast<size_t>(g.first_joint + a);
        const double t = model.axis_sign[joint] * phi[a];
        theta[a] = wrapNear(t, reference[g.first_joint + a]);
        cost += std::pow(theta[a] - reference[g.first_joint + a], 2);
      } else {
        theta[a] = wrapNear(phi[a], 0.0);  // the dropped rotation: prefer it small
        cost += theta[a] * theta[a];
      }
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = theta;
    }
  }
  Eigen::Matrix3d realized = Eigen::Matrix3d::Identity();
  for (int a = 0; a < g.kept; ++a) {
    const auto joint = static_cast<size_t>(g.first_joint + a);
    q[g.first_joint + a] = best[a];
    realized = realized * axisRotation(model.axis_index[joint], model.axis_sign[joint] * best[a]);
  }
  return realized;
}

BodyDimensions dimensionsFromTpose(const UpperBodyRecording& recording) {
  BodyDimensions d;
  d.offsets[0] = Eigen::Vector3d::Zero();
  for (int s = 1; s < kBodySegmentCount; ++s) {
    const SegmentPose& parent = recording.tpose[static_cast<size_t>(s - 1)];
    const SegmentPose& child = recording.tpose[static_cast<size_t>(s)];
    d.offsets[static_cast<size_t>(s)] =
        parent.orientation.normalized().conjugate() * (child.position - parent.position);
  }
  d.hand_length = 0.35 * d.offsets[static_cast<size_t>(BodySegment::Hand)].norm();
  return d;
}

void computeHandTrajectory(const UpperBodyModel& model, MappedMotion& motion) {
  if (motion.q.rows() != kUpperBodyDof)
    throw std::invalid_argument("computeHandTrajectory: q must have 19 rows");
  if (!(motion.dt > 0.0)) throw std::invalid_argument("computeHandTrajectory: dt must be > 0");
  core::ChainData data(model.chain);
  const int n = motion.frames();
  motion.hand.resize(static_cast<size_t>(n));
  motion.hand_velocity.setZero(6, n);
  for (int t = 0; t < n; ++t) {
    motion.hand[static_cast<size_t>(t)] =
        core::chainForwardKinematics(model.chain, data, motion.q.col(t));
    if (t == 0) continue;
    const core::Transform& now = motion.hand[static_cast<size_t>(t)];
    const core::Transform& before = motion.hand[static_cast<size_t>(t - 1)];
    motion.hand_velocity.col(t).head<3>() = (now.translation - before.translation) / motion.dt;
    motion.hand_velocity.col(t).tail<3>() =
        core::rotationError(now.rotation, before.rotation) / motion.dt;
  }
}

MappedMotion mapRecording(const UpperBodyModel& model, const UpperBodyRecording& recording) {
  if (!(recording.frame_rate > 0.0))
    throw std::invalid_argument(recording.source + ": recording has no frame rate");
  if (recording.frames.size() < 2)
    throw std::invalid_argument(recording.source + ": recording needs at least 2 frames");
  MappedMotion motion;
  motion.dt = 1.0 / recording.frame_rate;
  const int n = static_cast<int>(recording.frames.size());
  motion.q.setZero(kUpperBodyDof, n);
  Eigen::VectorXd reference(kUpperBodyDof);
  for (int j = 0; j < kUpperBodyDof; ++j)
    reference[j] = 0.5 * (upperBodyLowerLimits()[static_cast<size_t>(j)] +
                          upperBodyUpperLimits()[static_cast<size_t>(j)]);
  Eigen::VectorXd q(kUpperBodyDof);
  for (int t = 0; t < n; ++t) {
    const BodySegmentPoses& poses = recording.frames[static_cast<size_t>(t)];
    const Eigen::Matrix3d hip = poses[0].orientation.normalized().toRotationMatrix();
    Eigen::Matrix3d parent = Eigen::Matrix3d::Identity();  // model orientation, hip frame
    for (int s = 1; s < kBodySegmentCount; ++s) {
      const Eigen::Matrix3d child =
          hip.transpose() *
          poses[static_cast<size_t>(s)].orientation.normalized().toRotationMatrix();
      parent = parent * decomposeJointRotation(model, static_cast<BodySegment>(s),
                                               parent.transpose() * child, reference, q);
    }
    motion.q.col(t) = q;
    reference = q;
  }
  computeHandTrajectory(model, motion);
  return motion;
}

BodySegmentPoses segmentPoses(const UpperBodyModel& model, core::ChainData& data,
                              const core::Transform& hip,
                              const Eigen::Ref<const Eigen::VectorXd>& q) {
  core::chainForwardKinematics(model.chain, data, q);
  BodySegmentPoses poses;
  for (int s = 0; s < kBodySegmentCount; ++s) {
    const int element = model.segment_element[static_cast<size_t>(s)];
    core::Transform local;
    if (element >= 0) {
      local = data.element_poses[static_cast<size_t>(element)];
      local.rotation = local.rotation * model.segment_alignment[static_cast<size_t>(s)];
    }
    poses[static_cast<size_t>(s)].position = hip.rotation * local.translation + hip.translation;
    poses[static_cast<size_t>(s)].orientation = Eigen::Quaterniond(hip.rotation * local.rotation);
  }
  return poses;
}

}  // namespace mobimo::motor
