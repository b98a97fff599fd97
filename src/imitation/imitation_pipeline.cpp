#include <mobimo/imitation/imitation_pipeline.hpp>

#include <mobimo/core/kinematics.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numeric>
#include <random>
#include <span>
#include <string>

namespace mobimo::imitation {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kGravity = 9.81;  ///< [m/s^2] (linear inverted pendulum of dynamic_stepping)

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Eigen::Vector3d limitStep(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double max_step) {
  const Eigen::Vector3d step = to - from;
  const double length = step.norm();
  return length > max_step && length > 0.0 ? Eigen::Vector3d(from + step * (max_step / length))
                                           : to;
}

// Pushes two targets apart symmetrically until they are `distance` apart.
void separate(Eigen::Vector3d& a, Eigen::Vector3d& b, double distance,
              const Eigen::Vector3d& fallback_axis) {
  Eigen::Vector3d d = a - b;
  const double length = d.norm();
  if (length >= distance) return;
  const Eigen::Vector3d axis = length > 1e-9 ? Eigen::Vector3d(d / length) : fallback_axis;
  const double push = 0.5 * (distance - length);
  a += push * axis;
  b -= push * axis;
}

core::Transform soleWorldPose(const core::Model& model, const core::Data& data,
                              const core::Sole& sole) {
  return core::framePose(model, data, sole.frame);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// independent static-stability check

SupportStability checkSupportStability(const core::Model& model, const core::Data& data,
                                       const std::array<core::Sole, 2>& soles, SupportMode support,
                                       const ImitationParams& params) {
  SupportStability out;
  std::array<core::Transform, 2> pose = {soleWorldPose(model, data, soles[0]),
                                         soleWorldPose(model, data, soles[1])};
  std::array<bool, 2> in_support = {support != SupportMode::Right, support != SupportMode::Left};
  std::array<Eigen::Vector3d, 2> centre;
  for (int s = 0; s < 2; ++s) {
    const core::Sole& sole = soles[static_cast<size_t>(s)];
    centre[static_cast<size_t>(s)] =
        pose[static_cast<size_t>(s)] *
        Eigen::Vector3d(0.5 * (sole.min_x + sole.max_x), 0.5 * (sole.min_y + sole.max_y), 0.0);
  }
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (int s = 0; s < 2; ++s)
    if (in_support[static_cast<size_t>(s)]) normal += pose[static_cast<size_t>(s)].rotation.col(2);
  normal.normalize();
  // ground plane through the lowest support sole centre
  double ground = std::numeric_limits<double>::infinity();
  for (int s = 0; s < 2; ++s)
    if (in_support[static_cast<size_t>(s)])
      ground = std::min(ground, centre[static_cast<size_t>(s)].dot(normal));
  out.contacts_ok = true;
  for (int s = 0; s < 2; ++s) {
    const auto i = static_cast<size_t>(s);
    const double height = centre[i].dot(normal) - ground;
    if (in_support[i]) {
      const double tilt = std::acos(std::clamp(pose[i].rotation.col(2).dot(normal), -1.0, 1.0));
      if (tilt > params.contact_tilt_tolerance || height > params.contact_height_tolerance)
        out.contacts_ok = false;
    } else {
      // the swing sole must not penetrate the ground (lowest corner)
      const core::Sole& sole = soles[i];
      for (const double x : {sole.min_x, sole.max_x})
        for (const double y : {sole.min_y, sole.max_y})
          if ((pose[i] * Eigen::Vector3d(x, y, 0.0)).dot(normal) - ground <
              -params.contact_height_tolerance)
            out.contacts_ok = false;
    }
  }
  // CoM and support rectangles projected along the normal onto the ground plane
  const Eigen::Vector3d e1 = normal.unitOrthogonal();
  const Eigen::Vector3d e2 = normal.cross(e1);
  std::array<Eigen::Vector2d, 8> corners;
  size_t n = 0;
  for (int s = 0; s < 2; ++s) {
    const auto i = static_cast<size_t>(s);
    if (!in_support[i]) continue;
    const core::Sole& sole = soles[i];
    for (const double x : {sole.min_x, sole.max_x})
      for (const double y : {sole.min_y, sole.max_y}) {
        const Eigen::Vector3d p = pose[i] * Eigen::Vector3d(x, y, 0.0);
        corners[n++] = Eigen::Vector2d(p.dot(e1), p.dot(e2));
      }
  }
  const core::SupportPolygon polygon =
      core::convexHull(std::span<const Eigen::Vector2d>(corners.data(), n));
  const Eigen::Vector3d com = core::centerOfMass(model, data);
  out.margin_m = core::signedDistance(polygon, Eigen::Vector2d(com.dot(e1), com.dot(e2)));
  out.stable = out.contacts_ok && out.margin_m >= params.stability_margin;
  return out;
}

// ---------------------------------------------------------------------------------------------
// construction and calibration

ImitationPipeline::ImitationPipeline(const core::Model& model,
                                     const core::SemanticDescription& semantic,
                                     const RobotImitationConfig& config, ImitationParams params)
    : model_(model), config_(config), params_(params), data_(model), detector_(params.support) {
  const std::string where = config.source.empty() ? std::string("robot config") : config.source;
  if (params.dynamic_stepping && !(params.capture_point_rate > 0.0))
    throw ImitationError("imitation params: capture_point_rate must be > 0 (got " +
                         std::to_string(params.capture_point_rate) + ")");
  if (params.limit_offset_acceleration && !(params.offset_acceleration > 0.0))
    throw ImitationError("imitation params: offset_acceleration must be > 0 (got " +
                         std::to_string(params.offset_acceleration) + ")");
  if (!(params.trunk_tilt_speed >= 0.0))
    throw ImitationError("imitation params: trunk_tilt_speed must be >= 0 (got " +
                         std::to_string(params.trunk_tilt_speed) + ")");
  const auto frame_index = [&](const std::string& name, const std::string& what) {
    const std::optional<int> f = model.findFrame(name);
    if (!f)
      throw ImitationError(where + ": " + what + " '" + name + "' is not a link of robot '" +
                           model.name + "'");
    return *f;
  };
  chains_.reserve(kLimbCount);
  for (size_t l = 0; l < kLimbCount; ++l) {
    const LimbConfig& limb = config.limbs[l];
    const std::string name = limbName(static_cast<Limb>(l));
    frame_index(limb.root, name + " root");
    tip_frames_[l] = frame_index(limb.tip, name + " tip");
    frame_index(limb.base, name + " base");
    if (!limb.end.empty()) frame_index(limb.end, name + " end");
    if (limb.root != config.limbs[0].root)
      throw ImitationError(where + ": every chain must start at the same trunk frame ('" +
                           config.limbs[0].root + "' vs '" + limb.root + "' of " + name + ")");
    for (const std::string& joint : limb.locked)
      if (!model.findVariable(joint))
        throw ImitationError(where + ": " + name + " locks unknown joint '" + joint + "'");
    try {
      chains_.emplace_back(model, limb.root, limb.tip, limb.locked);
    } catch (const std::invalid_argument& e) {
      throw ImitationError(where + ": " + name + ": " + e.what());
    }
    if (chains_.back().dof() == 0 || chains_.back().dof() > core::kIkMaxDof)
      throw ImitationError(where + ": " + name + " has " + std::to_string(chains_.back().dof()) +
                           " joints");
  }
  for (size_t a = 0; a < kLimbCount; ++a)
    for (size_t b = a + 1; b < kLimbCount; ++b)
      for (const int v : chains_[a].variables())
        if (std::find(chains_[b].variables().begin(), chains_[b].variables().end(), v) !=
            chains_[b].variables().end())
          throw ImitationError(where + ": joint '" + model.variable_names[static_cast<size_t>(v)] +
                               "' is on both " + limbName(static_cast<Limb>(a)) + " and " +
                               limbName(static_cast<Limb>(b)) + " (lock it on one of them)");
  root_frame_ = model.frameIndex(config.limbs[0].root);
  for (size_t l = 0; l < kLimbCount; ++l) {
    chain_data_.emplace_back(chains_[l]);
    workspaces_.emplace_back(chains_[l]);
  }
  if (params_.arm_branch_seeds) {
    if (params_.branch_seed_count < 1 || params_.branch_seed_count > 64)
      throw ImitationError(where + ": branch_seed_count must be in [1, 64]");
    for (const Limb arm : {Limb::LeftArm, Limb::RightArm})
      seed_tables_.emplace_back(chains_[static_cast<size_t>(arm)], params_.branch_seed_samples);
  }
  q_chain_.resize(core::kIkMaxDof);
  // soles
  for (int s = 0; s < 2; ++s) {
    const std::string& link = config.soles[static_cast<size_t>(s)];
    sole_frames_[static_cast<size_t>(s)] = frame_index(link, "sole");
    const auto it = std::find_if(semantic.soles.begin(), semantic.soles.end(),
                                 [&](const core::SoleRectangle& r) { return r.link == link; });
    if (it == semantic.soles.end())
      throw ImitationError(where + ": sole '" + link + "' has no rectangle in the SRDF of '" +
                           model.name + "'");
    soles_[static_cast<size_t>(s)] = core::resolveSoles(model, {*it}).front();
    sole_centre_local_[static_cast<size_t>(s)] =
        Eigen::Vector3d(0.5 * (it->min_x + it->max_x), 0.5 * (it->min_y + it->max_y), 0.0);
  }
  const auto joint_values = [&](const JointValues& values, const std::string& what) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
    for (const auto& [joint, value] : values) {
      const std::optional<int> v = model.findVariable(joint);
      if (!v) throw ImitationError(where + ": " + what + " names unknown joint '" + joint + "'");
      q[*v] = value;
    }
    return model.clampToLimits(q);
  };
  q_config_reference_ = joint_values(config.reference, "reference");
  q_reference_ = q_config_reference_;
  q_stance_ = config.stance.empty() ? q_reference_ : joint_values(config.stance, "stance");
  for (size_t l = 0; l < kLimbCount; ++l) base_frames_[l] = model.frameIndex(config.limbs[l].base);
  sampleReach();
  q_ = q_reference_;
  q_last_stable_ = q_;
  q_frame_start_ = q_;
}

Eigen::Vector3d ImitationPipeline::basePoint(size_t limb) const {
  return root_pose_inverse_ * core::framePose(model_, data_, base_frames_[limb]).translation;
}

// The reachable shell of each limb: the shortest and longest distance from its base to its tip
// over the joint ranges. Seeded uniform samples, then coordinate sweeps from the best sample of
// each bound over a grid that includes both limits of every joint (extremes sit at limits).
void ImitationPipeline::sampleReach() {
  std::mt19937_64 generator(0x7265616368ULL);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr int kSamples = 1024, kGrid = 33, kSweeps = 3;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model_.nq);
  const auto reach = [&](size_t l, const Eigen::VectorXd& q) {
    q_ = q;
    forward();
    return (tipPose(l).translation - basePoint(l)).norm();
  };
  for (size_t l = 0; l < kLimbCount; ++l) {
    const core::Chain& chain = chains_[l];
    const auto n = chain.variables().size();
    const auto limit = [&](size_t i, double t) {
      const double lo = chain.lowerLimits()[static_cast<Eigen::Index>(i)];
      const double hi = chain.upperLimits()[static_cast<Eigen::Index>(i)];
      return std::isfinite(lo) && std::isfinite(hi) ? lo + (hi - lo) * t : 0.0;
    };
    Eigen::VectorXd best_min = model_.clampToLimits(zero), best_max = best_min;
    double r_min = reach(l, best_min), r_max = r_min;
    for (int k = 0; k < kSamples; ++k) {
      Eigen::VectorXd q = zero;
      for (size_t i = 0; i < n; ++i) q[chain.variables()[i]] = limit(i, unit(generator));
      const double r = reach(l, q);
      if (r < r_min) r_min = r, best_min = q;
      if (r > r_max) r_max = r, best_max = q;
    }
    for (int sweep = 0; sweep < kSweeps; ++sweep)
      for (size_t i = 0; i < n; ++i)
        for (int g = 0; g < kGrid; ++g) {
          const double value = limit(i, g / (kGrid - 1.0));
          Eigen::VectorXd q = best_min;
          q[chain.variables()[i]] = value;
          double r = reach(l, q);
          if (r < r_min) r_min = r, best_min = q;
          q = best_max;
          q[chain.variables()[i]] = value;
          r = reach(l, q);
          if (r > r_max) r_max = r, best_max = q;
        }
    reach_min_[l] = r_min;
    reach_max_[l] = r_max;
  }
}

void ImitationPipeline::forward() {
  core::forwardKinematics(model_, data_, q_);
  root_pose_inverse_ = core::framePose(model_, data_, root_frame_).inverse();
}

core::Transform ImitationPipeline::tipPose(size_t limb) const {
  return root_pose_inverse_ * core::framePose(model_, data_, tip_frames_[limb]);
}

Eigen::Vector3d ImitationPipeline::soleCentre(int side) const {
  const auto s = static_cast<size_t>(side);
  return root_pose_inverse_ *
         (core::framePose(model_, data_, sole_frames_[s]) * sole_centre_local_[s]);
}

void ImitationPipeline::start(const MocapMetadata& metadata, const MocapFrame* fallback_reference) {
  const MocapFrame* reference = metadata.reference();
  if (!reference) reference = fallback_reference;
  if (!reference)
    throw ImitationError(metadata.source +
                         ": no reference posture (no MVNX tpose or BVH rest frame)");
  upper_body_ = metadata.upperBodyOnly();
  extractor_.reset();
  PostureExtractor extractor(metadata, !upper_body_);
  extractor.setReference(*reference);
  extractor_ = std::move(extractor);
  const HumanPosture& human_reference = extractor_->reference();
  detector_ = SupportDetector(params_.support);
  detector_.setReferenceDifference(human_reference.left_foot.z() - human_reference.right_foot.z());

  const auto frozen_reference = [&](size_t l) {
    return upper_body_ && isLeg(static_cast<Limb>(l));
  };
  q_reference_ = q_config_reference_;
  // robot reference tips (T-pose) and limb lengths (zero configuration: limbs stretched)
  std::array<Eigen::Vector3d, kLimbCount> robot_reference;
  std::array<double, kLimbCount> robot_lengths{};
  q_ = Eigen::VectorXd::Zero(model_.nq);
  forward();
  for (size_t l = 0; l < kLimbCount; ++l) {
    const LimbConfig& limb = config_.limbs[l];
    const Eigen::Vector3d base =
        root_pose_inverse_ *
        core::framePose(model_, data_, model_.frameIndex(limb.base)).translation;
    const Eigen::Vector3d end =
        root_pose_inverse_ *
        core::framePose(model_, data_, model_.frameIndex(limb.end.empty() ? limb.tip : limb.end))
            .translation;
    robot_lengths[l] = (end - base).norm();
  }
  // The robot reference must be the same posture as the human one (section 2.3.1). Where a
  // human reference limb points elsewhere than the robot's configured T-pose limb (e.g. a BVH rest
  // pose with hanging arms), the robot limb is turned onto the human limb direction about its
  // base (length kept) and solved by IK.
  q_ = q_reference_;
  forward();
  for (size_t l = 0; l < kLimbCount; ++l) {
    if (frozen_reference(l)) continue;
    const Eigen::Vector3d base =
        root_pose_inverse_ *
        core::framePose(model_, data_, model_.frameIndex(config_.limbs[l].base)).translation;
    const Eigen::Vector3d robot_limb = tipPose(l).translation - base;
    const Eigen::Vector3d human_dir = human_reference.end_effectors[l].normalized();
    if (robot_limb.normalized().dot(human_dir) > std::cos(params_.reference_tolerance)) continue;
    const Eigen::Vector3d target =
        base + Eigen::Quaterniond::FromTwoVectors(robot_limb, human_dir) * robot_limb;
    const core::Chain& chain = chains_[l];
    const auto n = static_cast<Eigen::Index>(chain.variables().size());
    auto qc = q_chain_.head(n);
    for (Eigen::Index i = 0; i < n; ++i) qc[i] = q_[chain.variables()[static_cast<size_t>(i)]];
    core::solveDls(chain, chain_data_[l], workspaces_[l], core::IkTask::position(target), qc,
                   core::DlsParams::toTolerance(500));
    for (Eigen::Index i = 0; i < n; ++i) q_[chain.variables()[static_cast<size_t>(i)]] = qc[i];
    forward();
  }
  q_reference_ = q_;
  for (size_t l = 0; l < kLimbCount; ++l) robot_reference[l] = tipPose(l).translation;
  std::array<bool, kLimbCount> frozen{};
  frozen[2] = frozen[3] = upper_body_;
  calibration_ = calibrateMapping(human_reference, extractor_->limbLengths(), robot_reference,
                                  robot_lengths, frozen);
  stance_offset_ = comOffset(root_pose_inverse_ * core::centerOfMass(model_, data_), soleCentre(0),
                             soleCentre(1));
  for (size_t l = 0; l < kLimbCount; ++l) previous_tips_[l] = robot_reference[l];
  for (auto& ws : workspaces_) ws.resetHistory();
  frame_dt_ = metadata.frame_rate > 0.0 ? 1.0 / metadata.frame_rate : 0.0;
  first_frame_ = true;
  first_ik_frame_ = true;
  catching_up_ = false;
  robot_support_ = last_stable_support_ = SupportMode::Double;
  robot_offset_ = last_stable_offset_ = stance_offset_;
  swing_down_ = true;
  swing_height_ = 0.0;
  double_support_time_ = 1e9;
  offset_velocity_ = 0.0;
  ground_normal_ = Eigen::Vector3d::UnitZ();
  q_last_stable_ = q_;
  last_sole_centre_ = {soleCentre(0), soleCentre(1)};
  sole_difference_ = last_sole_centre_[1] - last_sole_centre_[0];
  sole_difference_.z() = 0.0;
}

void ImitationPipeline::resumeFrom(const Eigen::VectorXd& q) {
  if (!extractor_) throw ImitationError("imitation pipeline: resumeFrom() before start()");
  if (q.size() != model_.nq)
    throw std::invalid_argument("resumeFrom: q has " + std::to_string(q.size()) +
                                " values, model " + std::to_string(model_.nq));
  q_ = model_.clampToLimits(q);
  forward();
  q_last_stable_ = q_;
  robot_support_ = last_stable_support_ = SupportMode::Double;
  robot_offset_ = last_stable_offset_ = comOffset(
      root_pose_inverse_ * core::centerOfMass(model_, data_), soleCentre(0), soleCentre(1));
  swing_down_ = true;
  swing_height_ = 0.0;
  double_support_time_ = 1e9;
  offset_velocity_ = 0.0;
  ground_normal_ = Eigen::Vector3d::UnitZ();
  for (size_t l = 0; l < kLimbCount; ++l) previous_tips_[l] = tipPose(l).translation;
  for (auto& ws : workspaces_) ws.resetHistory();
  first_frame_ = false;
  catching_up_ = true;
  last_sole_centre_ = {soleCentre(0), soleCentre(1)};
  sole_difference_ = last_sole_centre_[1] - last_sole_centre_[0];
  sole_difference_.z() = 0.0;
}

// ---------------------------------------------------------------------------------------------
// per frame

int ImitationPipeline::solveFoot(int side, const Eigen::Vector3d& centre,
                                 const Eigen::Vector3d& normal) {
  const size_t limb =
      side == 0 ? static_cast<size_t>(Limb::LeftLeg) : static_cast<size_t>(Limb::RightLeg);
  const core::Transform pose = tipPose(limb);
  const Eigen::Matrix3d rotation =
      Eigen::Quaterniond::FromTwoVectors(pose.rotation.col(2), normal).toRotationMatrix() *
      pose.rotation;
  const Eigen::Vector3d origin = centre - rotation * sole_centre_local_[static_cast<size_t>(side)];
  const core::Chain& chain = chains_[limb];
  const auto& variables = chain.variables();
  const auto n = static_cast<Eigen::Index>(variables.size());
  auto qc = q_chain_.head(n);
  for (Eigen::Index i = 0; i < n; ++i) qc[i] = q_[variables[static_cast<size_t>(i)]];
  const core::IkTask task = core::IkTask::positionAxis(origin, normal);
  const core::IkResult r =
      params_.exact_foot_ik
          ? core::solveExact(chain, chain_data_[limb], workspaces_[limb], task, qc,
                             params_.exact_foot)
          : core::solveDls(chain, chain_data_[limb], workspaces_[limb], task, qc, params_.foot_ik);
  for (Eigen::Index i = 0; i < n; ++i) q_[variables[static_cast<size_t>(i)]] = qc[i];
  forward();
  return r.iterations;
}

void ImitationPipeline::postprocessTargets(double dt) {
  constexpr size_t kL = static_cast<size_t>(Limb::LeftArm),
                   kR = static_cast<size_t>(Limb::RightArm);
  constexpr size_t kLL = static_cast<size_t>(Limb::LeftLeg);
  constexpr size_t kRL = static_cast<size_t>(Limb::RightLeg);
  // end-effector separation (hands, feet)
  separate(targets_[kL], targets_[kR], params_.hand_separation, Eigen::Vector3d::UnitY());
  if (params_.separate_feet_laterally) {
    // the left sole stays at least foot_separation to the left of the right one (trunk y):
    // pushing apart along their difference would push crossed feet further across
    const double gap = targets_[kLL].y() - targets_[kRL].y();
    if (gap < params_.foot_separation) {
      const double push = 0.5 * (params_.foot_separation - gap);
      targets_[kLL].y() += push;
      targets_[kRL].y() -= push;
    }
  } else {
    separate(targets_[kLL], targets_[kRL], params_.foot_separation, Eigen::Vector3d::UnitY());
  }
  // speed of non-support end-effectors while the CoM follows a controlled path: in single
  // support, while the CoM is being moved over a foot for one (human in single support), or
  // while the offset control is velocity-limited (the CoM lags its target); hands, and the
  // swing foot. Following the human's double-support offset within the limit is no shift.
  const double goal = targetOffset(result_.human_support, result_.human_offset);
  const bool shifting =
      robot_support_ != SupportMode::Double ||
      (!params_.hand_limit_in_single_support_only &&
       (result_.human_support != SupportMode::Double ||
        std::abs(goal - robot_offset_) > offsetVelocityLimit(robot_offset_, params_.offset) * dt));
  if (shifting) {
    targets_[kL] = limitStep(previous_tips_[kL], targets_[kL], params_.hand_speed_limit * dt);
    targets_[kR] = limitStep(previous_tips_[kR], targets_[kR], params_.hand_speed_limit * dt);
  }
  if (robot_support_ == SupportMode::Left)
    targets_[kRL] = limitStep(previous_tips_[kRL], targets_[kRL], params_.foot_speed_limit * dt);
  if (robot_support_ == SupportMode::Right)
    targets_[kLL] = limitStep(previous_tips_[kLL], targets_[kLL], params_.foot_speed_limit * dt);
  if (robot_support_ == SupportMode::Double) {
    // both feet stay on the ground: their height difference along the ground normal changes at
    // most at the foot speed limit (no sudden tilt of the whole robot)
    const Eigen::Vector3d& n = ground_normal_;
    const double before = (previous_tips_[kRL] - previous_tips_[kLL]).dot(n);
    const double wanted = (targets_[kRL] - targets_[kLL]).dot(n);
    // while the robot waits in double support for a human single support, the lifted human foot
    // stays on the ground
    const double max_change =
        result_.human_support == SupportMode::Double ? params_.foot_speed_limit * dt : 0.0;
    const double allowed = before + std::clamp(wanted - before, -max_change, max_change);
    const double correction = wanted - allowed;
    if (params_.keep_leg_height && result_.human_support == SupportMode::Left) {
      targets_[kRL] -= correction * n;  // the human's swing foot comes down to the ground
    } else if (params_.keep_leg_height && result_.human_support == SupportMode::Right) {
      targets_[kLL] += correction * n;
    } else {
      // split between both feet: their mean height then includes half the lifted foot's
      targets_[kRL] -= 0.5 * correction * n;
      targets_[kLL] += 0.5 * correction * n;
    }
  }
}

ImitationPipeline::PendulumLine ImitationPipeline::pendulumLine() {
  forward();
  PendulumLine line;
  const Eigen::Vector3d& n = ground_normal_;
  const Eigen::Vector3d d = sole_difference_ - sole_difference_.dot(n) * n;
  line.length = std::max(d.norm(), 1e-6);
  const Eigen::Vector3d u = d / line.length;
  const Eigen::Vector3d com = root_pose_inverse_ * core::centerOfMass(model_, data_);
  const Eigen::Vector3d left = soleCentre(0), right = soleCentre(1);
  const Eigen::Vector3d ground = robot_support_ == SupportMode::Left    ? left
                                 : robot_support_ == SupportMode::Right ? right
                                                                        : 0.5 * (left + right);
  line.omega = std::sqrt(kGravity / std::max((com - ground).dot(n), 0.05));
  for (size_t s = 0; s < 2; ++s) {
    const core::Sole& sole = soles_[s];
    const Eigen::Matrix3d r =
        root_pose_inverse_.rotation * core::framePose(model_, data_, sole_frames_[s]).rotation;
    const Eigen::Vector3d local = r.transpose() * u;
    const Eigen::Vector2d direction = local.head<2>().norm() > 1e-9
                                          ? Eigen::Vector2d(local.head<2>().normalized())
                                          : Eigen::Vector2d::UnitX();
    // the sole shrunk by the stability margin reaches this far from its centre along the line
    line.reach[s] =
        shrunkRectangleReach(0.5 * (sole.max_x - sole.min_x), 0.5 * (sole.max_y - sole.min_y),
                             params_.stability_margin, direction);
  }
  return line;
}

std::pair<double, double> ImitationPipeline::PendulumLine::zmpInterval(SupportMode support) const {
  switch (support) {
    case SupportMode::Left:
      return {-reach[0], reach[0]};
    case SupportMode::Right:
      return {length - reach[1], length + reach[1]};
    case SupportMode::Double:
      break;
  }
  return {-reach[0], length + reach[1]};
}

int ImitationPipeline::stabilize(double dt, FrameResult& result) {
  int iterations = 0;
  const double goal = targetOffset(result.human_support, result.human_offset);
  double target = 0.0;
  const bool pendulum = params_.dynamic_stepping && dt > 0.0;
  if (pendulum) {
    // the CoM along the line between the planted feet is a linear inverted pendulum; its
    // zero-moment point stays inside the support polygon (shrunk by the stability margin), and a
    // foot is lifted only once the CoM and its capture point are over the stance sole
    const PendulumLine line = pendulumLine();
    const PendulumState state{robot_offset_ * line.length, offset_velocity_ * line.length};
    const double xi = capturePoint(state, line.omega);
    const auto over = [&](SupportMode stance) {
      const auto [lo, hi] = line.zmpInterval(stance);
      return state.position >= lo && state.position <= hi && xi >= lo && xi <= hi;
    };
    if (robot_support_ == SupportMode::Double) {
      if (result.human_support == SupportMode::Left && over(SupportMode::Left))
        robot_support_ = SupportMode::Left;
      else if (result.human_support == SupportMode::Right && over(SupportMode::Right))
        robot_support_ = SupportMode::Right;
    } else {
      robot_support_ = nextRobotSupport(robot_support_, result.human_support, robot_offset_,
                                        params_.postprocess ? swing_down_ : true);
    }
    // a step that has started ends over the stance foot: the goal is its centre until the swing
    // foot is down again
    const double end = robot_support_ == SupportMode::Double
                           ? std::clamp(goal, 0.0, 1.0) * line.length
                       : robot_support_ == SupportMode::Left ? 0.0
                                                             : line.length;
    const auto [lo, hi] = line.zmpInterval(robot_support_);
    const PendulumState next =
        stepPendulum(state, end, lo, hi, line.omega, dt, params_.capture_point_rate);
    target = next.position / line.length;
    offset_velocity_ = next.velocity / line.length;
    if (target < 0.0 || target > 1.0) {
      target = std::clamp(target, 0.0, 1.0);
      offset_velocity_ = 0.0;
    }
  } else {
    robot_support_ =
        nextRobotSupport(robot_support_, result.human_support, robot_offset_,
                         params_.postprocess ? swing_down_ : true,
                         params_.early_single_support ? params_.single_support_entry_offset : 0.0);
    if (robot_support_ == SupportMode::Double)
      target = stepOffset(robot_offset_, goal, dt, params_.offset);
    else if (params_.early_single_support)
      // entered before the offset reached the foot: the CoM continues towards the foot centre
      target = stepOffset(robot_offset_, robot_support_ == SupportMode::Left ? 0.0 : 1.0, dt,
                          params_.offset);
    else
      target = robot_support_ == SupportMode::Left ? 0.0 : 1.0;
  }
  if (params_.limit_offset_acceleration && !pendulum && dt > 0.0) {
    // the offset's velocity changes at most by offset_acceleration * dt per frame, and is at most
    // what still stops at the end point (the goal, or the foot in single support)
    const double acceleration = params_.offset_acceleration;
    const double end = robot_support_ == SupportMode::Double ? std::clamp(goal, 0.0, 1.0)
                       : robot_support_ == SupportMode::Left ? 0.0
                                                             : 1.0;
    const double e = end - robot_offset_;
    // the fastest speed that still stops at the end with steps decreasing by acceleration * dt
    const double half_step = 0.5 * acceleration * dt;
    const double stopping =
        std::sqrt(half_step * half_step + 2.0 * acceleration * std::abs(e)) - half_step;
    const double wanted =
        std::copysign(std::min(std::abs(target - robot_offset_) / dt, stopping), e);
    const double v = std::clamp(wanted, offset_velocity_ - acceleration * dt,
                                offset_velocity_ + acceleration * dt);
    target = std::clamp(robot_offset_ + v * dt, 0.0, 1.0);
    if (std::abs(end - target) < 1e-4 && std::abs(v) < acceleration * dt) target = end;
    offset_velocity_ = (target - robot_offset_) / dt;
  }
  const int passes = std::max(1, params_.stabilization_passes);
  // planted feet and a pelvis shift (upright_trunk, dynamic_stepping)
  const bool planted = params_.upright_trunk || params_.dynamic_stepping;
  // upright_trunk: the ground normal turns from the last frame's towards `wanted` at most at
  // trunk_tilt_speed (0: the trunk's vertical throughout)
  const Eigen::Vector3d last_normal = ground_normal_;
  const auto turned = [&](const Eigen::Vector3d& wanted) -> Eigen::Vector3d {
    if (params_.trunk_tilt_speed <= 0.0) return Eigen::Vector3d::UnitZ();
    const double angle = std::acos(std::clamp(last_normal.dot(wanted), -1.0, 1.0));
    const double step = params_.trunk_tilt_speed * dt;
    if (angle <= step) return wanted;
    const Eigen::Vector3d axis = last_normal.cross(wanted).normalized();
    return (Eigen::AngleAxisd(step, axis) * last_normal).normalized();
  };
  for (int pass = 0; pass < passes; ++pass) {
    forward();
    const Eigen::Vector3d com = root_pose_inverse_ * core::centerOfMass(model_, data_);
    const Eigen::Vector3d left = soleCentre(0), right = soleCentre(1);
    if (robot_support_ == SupportMode::Double) {
      Eigen::Vector3d planted_left = left, planted_right = right;
      if (planted) {
        // planted feet: their relative position in the ground plane stays that of the last frame
        // (soles on a floor cannot slide against each other); the CoM shift below translates both
        const Eigen::Vector3d mid = 0.5 * (left + right);
        planted_left = mid - 0.5 * sole_difference_;
        planted_right = mid + 0.5 * sole_difference_;
      }
      FootRetarget retarget = planted
                                  ? translateDoubleSupport(com, planted_left, planted_right, target,
                                                           turned(Eigen::Vector3d::UnitZ()))
                                  : retargetDoubleSupport(com, left, right, target);
      ground_normal_ = retarget.normal;
      if (params_.keep_leg_height) {
        // common shift along the normal (keeps the offset and the normal): the feet's mean
        // height moves from the last frame's towards the post-processed targets' (the human's
        // support foot) at most at leg_height_speed, so the retargeting's lifts do not add up
        // to a crouch and a support change does not jerk the trunk
        const Eigen::Vector3d& n = retarget.normal;
        constexpr size_t kLL = static_cast<size_t>(Limb::LeftLeg);
        constexpr size_t kRL = static_cast<size_t>(Limb::RightLeg);
        const double before = 0.5 * (previous_tips_[kLL] + previous_tips_[kRL]).dot(n);
        // right after a touch-down the height is held: the foot that just landed may still
        // rebound, and shortening the legs then lifts it out of reach (the replay falls)
        const double wanted = double_support_time_ < params_.leg_height_settle_time
                                  ? before
                                  : 0.5 * (targets_[kLL] + targets_[kRL]).dot(n);
        const double step = params_.leg_height_speed * dt;
        double shift = before + std::clamp(wanted - before, -step, step) -
                       0.5 * (retarget.left + retarget.right).dot(n);
        // no foot beyond its leg's reach (the tilted 5-D foot task needs some slack)
        for (const size_t l : {kLL, kRL}) {
          const Eigen::Vector3d d = (l == kLL ? retarget.left : retarget.right) - basePoint(l);
          const double reach = reach_max_[l] - params_.leg_reach_margin - 0.01;
          // |d + s n|^2 <= reach^2  <=>  s^2 + 2 (d.n) s + |d|^2 - reach^2 <= 0
          const double b = d.dot(n), c = d.squaredNorm() - reach * reach;
          const double disc = b * b - c;
          if (disc < 0.0 || c > 0.0) {
            shift = std::max(shift, 0.0);  // already at the limit: only shorten
            continue;
          }
          shift = std::clamp(shift, -b - std::sqrt(disc), -b + std::sqrt(disc));
        }
        retarget.left += shift * n;
        retarget.right += shift * n;
      }
      iterations += solveFoot(0, retarget.left, retarget.normal);
      iterations += solveFoot(1, retarget.right, retarget.normal);
      // a foot that cannot reach its target along the normal (leg stretched): the other foot
      // follows along the normal, which keeps the soles coplanar and the CoM projection
      const double miss_left = (soleCentre(0) - retarget.left).dot(retarget.normal);
      const double miss_right = (soleCentre(1) - retarget.right).dot(retarget.normal);
      const double miss = miss_right - miss_left;
      if (params_.follow_missing_foot) {
        // the foot that missed by more (up at a stretched leg, down at a knee or ankle limit of
        // a crouch) sets the height, the other follows it along the normal
        if (std::abs(miss) > 0.5 * params_.touchdown_height) {
          if (std::abs(miss_right) > std::abs(miss_left))
            iterations +=
                solveFoot(0, retarget.left + miss_right * retarget.normal, retarget.normal);
          else
            iterations +=
                solveFoot(1, retarget.right + miss_left * retarget.normal, retarget.normal);
        }
      } else if (miss > 0.5 * params_.touchdown_height)
        iterations += solveFoot(0, soleCentre(0) + miss * retarget.normal, retarget.normal);
      else if (miss < -0.5 * params_.touchdown_height)
        iterations += solveFoot(1, soleCentre(1) - miss * retarget.normal, retarget.normal);
    } else {
      const int s = robot_support_ == SupportMode::Left ? 0 : 1;
      const int w = 1 - s;
      Eigen::Vector3d support = s == 0 ? left : right;
      Eigen::Vector3d swing = s == 0 ? right : left;
      Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
      bool shift_swing = false;
      if (planted) {
        if (pass == 0) {
          // the support foot stays where it stood (the mapping moved it); the swing foot moves
          // relative to it, at most at the foot speed limit towards the mapped relative position
          const Eigen::Vector3d wanted = swing - support;
          const Eigen::Vector3d before =
              last_sole_centre_[static_cast<size_t>(w)] - last_sole_centre_[static_cast<size_t>(s)];
          support = last_sole_centre_[static_cast<size_t>(s)];
          swing = support + limitStep(before, wanted, params_.foot_speed_limit * dt);
        }
        // the trunk stays upright: both feet move in the ground plane until the CoM is above the
        // target point (the pelvis shifts over the support foot instead of the robot leaning)
        const Eigen::Vector3d l = s == 0 ? support : swing, r = s == 0 ? swing : support;
        normal = turned(supportNormal(com, l, r, target));
        const Eigen::Vector3d shift = shiftUnder(com, l + target * (r - l), normal);
        support += shift;
        swing += shift;
        shift_swing = pass == 0 || shift.norm() > 1e-5;
      } else {
        normal = supportNormal(com, left, right, target);  // Eq. 2.12
      }
      ground_normal_ = normal;
      if (params_.postprocess) {
        // swing foot: above the ground; lowered flat onto it when the human has touched down
        const double height = (swing - support).dot(normal);
        const bool touchdown = result.human_support != robot_support_;
        // lowest height this frame: the foot descends from where it was in the previous frame at
        // the foot speed limit, near the ground (gentle touch-down) at the touch-down speed
        const double descent =
            params_.gentle_touchdown && swing_height_ <= params_.touchdown_slow_height
                ? params_.touchdown_speed * dt
                : params_.foot_speed_limit * dt;
        const double lowest = std::max(0.0, swing_height_ - descent);
        if (touchdown) {
          // lower the swing foot flat onto the ground, from where it was in the previous frame
          // (the mapping keeps pulling it towards the human's foot)
          if (pass == 0) touchdown_height_ = lowest;
          const double lowered = std::min(height, touchdown_height_);
          iterations += solveFoot(w, swing - (height - lowered) * normal, normal);
          // where the swing leg cannot reach the ground, the support leg bends by the rest
          // (moving the support sole along the normal keeps the CoM over its centre)
          const Eigen::Vector3d reached = soleCentre(w);
          const double rest = (reached - support).dot(normal) - lowered;
          if (rest > 0.5 * params_.touchdown_height) {
            iterations += solveFoot(s, support + rest * normal, normal);
            continue;
          }
        } else {
          const double floor =
              std::max(params_.swing_clearance, params_.gentle_touchdown ? lowest : 0.0);
          if (height < floor)
            iterations += solveFoot(w, swing + (floor - height) * normal, normal);
          else if (shift_swing)
            iterations += solveFoot(w, swing, normal);
        }
      }
      iterations += solveFoot(s, support, normal);
    }
  }
  forward();
  const Eigen::Vector3d com = root_pose_inverse_ * core::centerOfMass(model_, data_);
  const Eigen::Vector3d left = soleCentre(0), right = soleCentre(1);
  result.achieved_offset = comOffset(com, left, right);
  if (robot_support_ == SupportMode::Double) {
    swing_down_ = true;
    swing_height_ = 0.0;  // a new single support lifts the foot from the ground
    double_support_time_ += dt;
  } else {
    double_support_time_ = 0.0;
    const int s = robot_support_ == SupportMode::Left ? 0 : 1;
    const size_t swing_limb =
        s == 0 ? static_cast<size_t>(Limb::RightLeg) : static_cast<size_t>(Limb::LeftLeg);
    const Eigen::Vector3d& support = s == 0 ? left : right;
    const Eigen::Vector3d& swing = s == 0 ? right : left;
    const double height = (swing - support).dot(ground_normal_);
    swing_height_ = height;
    const double tilt =
        std::acos(std::clamp(tipPose(swing_limb).rotation.col(2).dot(ground_normal_), -1.0, 1.0));
    swing_down_ = std::abs(height) <= params_.touchdown_height &&
                  tilt <= 0.5 * params_.contact_tilt_tolerance;
  }
  robot_offset_ = target;
  result.robot_offset = target;
  result.robot_support = robot_support_;
  return iterations;
}

ImitationPipeline::StabilizationState ImitationPipeline::stabilizationState() const {
  return {robot_support_, robot_offset_,     ground_normal_,       swing_down_,
          swing_height_,  touchdown_height_, double_support_time_, offset_velocity_};
}

void ImitationPipeline::restore(const StabilizationState& state) {
  robot_support_ = state.robot_support;
  robot_offset_ = state.robot_offset;
  ground_normal_ = state.ground_normal;
  swing_down_ = state.swing_down;
  swing_height_ = state.swing_height;
  touchdown_height_ = state.touchdown_height;
  double_support_time_ = state.double_support_time;
  offset_velocity_ = state.offset_velocity;
}

// A frame whose stabilization failed the check is stabilized again from the legs of the last
// stable frame, first with the leg targets half way from the last stable feet, then with the feet
// where they were; the arms keep this frame's solution. The last stable legs had consistent
// contacts, so a small step from them usually has too, where the full step could not (a leg at
// a knee, ankle or hip-roll limit); without the retry every following frame starts from the
// held pose and fails the same way.
int ImitationPipeline::retryFromStableLegs(double dt, const StabilizationState& before,
                                           FrameResult& result) {
  int iterations = 0;
  const std::array<Eigen::Vector3d, kLimbCount> wanted = targets_;
  for (const double fraction : {0.5, 0.0}) {
    restore(before);
    ++result.retries;
    for (const Limb leg : {Limb::LeftLeg, Limb::RightLeg}) {
      const auto l = static_cast<size_t>(leg);
      for (const int v : chains_[l].variables()) q_[v] = q_last_stable_[v];
      targets_[l] = previous_tips_[l] + fraction * (wanted[l] - previous_tips_[l]);
      if (fraction > 0.0) iterations += solveLimb(l, params_.leg_ik);
    }
    iterations += stabilize(dt, result);
    result.stability = checkSupportStability(model_, data_, soles_, robot_support_, params_);
    if (result.stability.stable) {
      result.legs_held = fraction == 0.0;
      break;
    }
  }
  return iterations;
}

int ImitationPipeline::solveLimb(size_t limb, const core::DlsParams& dls) {
  const core::Chain& chain = chains_[limb];
  const auto& variables = chain.variables();
  const auto n = static_cast<Eigen::Index>(variables.size());
  auto qc = q_chain_.head(n);
  for (Eigen::Index i = 0; i < n; ++i) qc[i] = q_[variables[static_cast<size_t>(i)]];
  const core::IkTask task = core::IkTask::position(targets_[limb]);
  const core::IkResult r =
      core::solveDls(chain, chain_data_[limb], workspaces_[limb], task, qc, dls);
  int iterations = r.iterations;
  if (!isLeg(static_cast<Limb>(limb)) && params_.exact_arm_ik &&
      r.position_error_m > params_.exact_arm_threshold)
    iterations +=
        core::solveExact(chain, chain_data_[limb], workspaces_[limb], task, qc, params_.exact_arm)
            .iterations;
  for (Eigen::Index i = 0; i < n; ++i) q_[variables[static_cast<size_t>(i)]] = qc[i];
  return iterations;
}

int ImitationPipeline::trySeededBranches(size_t limb) {
  const core::Chain& chain = chains_[limb];
  core::ChainData& data = chain_data_[limb];
  const auto& variables = chain.variables();
  const auto n = static_cast<Eigen::Index>(variables.size());
  auto qc = q_chain_.head(n);
  for (Eigen::Index i = 0; i < n; ++i) qc[i] = q_[variables[static_cast<size_t>(i)]];
  const double local =
      (core::chainForwardKinematics(chain, data, qc).translation - targets_[limb]).norm();
  if (local <= params_.branch_threshold) return 0;
  const core::TipSeedTable& table =
      seed_tables_[limb == static_cast<size_t>(Limb::LeftArm) ? 0 : 1];
  std::array<std::size_t, 64> nearest{};
  const std::span<std::size_t> seeds(nearest.data(),
                                     static_cast<size_t>(params_.branch_seed_count));
  table.nearest(targets_[limb], seeds);
  const core::IkTask task = core::IkTask::position(targets_[limb]);
  int iterations = 0;
  double best = local - params_.branch_gain;
  bool found = false;
  for (const std::size_t seed : seeds) {
    seed_q_ = table.configuration(seed);
    iterations += core::solveExact(chain, data, workspaces_[limb], task, seed_q_, params_.exact_arm)
                      .iterations;
    const double error =
        (core::chainForwardKinematics(chain, data, seed_q_).translation - targets_[limb]).norm();
    if (error < best) {
      best = error;
      best_seed_q_ = seed_q_;
      found = true;
    }
  }
  if (found)
    for (Eigen::Index i = 0; i < n; ++i) q_[variables[static_cast<size_t>(i)]] = best_seed_q_[i];
  return iterations;
}

void ImitationPipeline::limitArmJointSpeed(size_t limb, double dt) {
  for (const int v : chains_[limb].variables()) {
    const double limit = model_.velocity_limits[v];
    if (!(limit > 0.0)) continue;
    const double step = params_.arm_joint_speed_scale * limit * dt;
    q_[v] = std::clamp(q_[v], q_frame_start_[v] - step, q_frame_start_[v] + step);
  }
}

const FrameResult& ImitationPipeline::process(const MocapFrame& frame, double dt) {
  if (!extractor_) throw ImitationError("imitation pipeline: process() before start()");
  const Clock::time_point start = Clock::now();
  const double cpu_start = threadCpuMs();
  FrameResult& result = result_;
  // posture extraction (throws before any state changes)
  extractor_->extract(frame, posture_);
  if (dt <= 0.0) {
    if (frame_dt_ > 0.0)
      dt = frame_dt_;
    else
      dt = !first_frame_ && frame.time > last_time_ ? frame.time - last_time_ : 1.0 / 30.0;
  }
  result = FrameResult{};
  result.time = frame.time;
  result.index = frame.index;
  result.human_support = upper_body_ ? SupportMode::Double : detector_.update(posture_);
  result.human_offset = upper_body_
                            ? stance_offset_
                            : comOffset(posture_.com, posture_.left_foot, posture_.right_foot);
  if (first_frame_) {
    robot_offset_ = targetOffset(SupportMode::Double, result.human_offset);
    first_frame_ = false;
  }
  last_time_ = frame.time;

  // mapping (Eqs. 2.3-2.6), post-processing of the targets (2.5), IK (Eqs. 2.7-2.10)
  mapPosture(calibration_, posture_, mapped_);
  forward();
  for (size_t l = 0; l < kLimbCount; ++l) {
    // radial clamp into the reachable shell (kept for the metric in both variants)
    const Eigen::Vector3d base = basePoint(l);
    const Eigen::Vector3d ray = mapped_[l] - base;
    const double r = ray.norm();
    const double lo = reach_min_[l];
    const double hi = std::max(
        reach_max_[l] - (isLeg(static_cast<Limb>(l)) ? params_.leg_reach_margin : 0.0), lo);
    reachable_[l] =
        r > 1e-9 ? Eigen::Vector3d(base + ray * (std::clamp(r, lo, hi) / r)) : mapped_[l];
    // distance to the shell itself (without the leg margin): a floor of the seed's error
    result.unreachable[l] = std::max({0.0, lo - r, r - reach_max_[l]});
  }
  {
    // half the amount by which the mapped left sole is less than a sole width left of the right
    // one: feet whose soles do not overlap side by side are at least that far off on average
    constexpr auto kLL = static_cast<size_t>(Limb::LeftLeg);
    constexpr auto kRL = static_cast<size_t>(Limb::RightLeg);
    const double width =
        0.5 * (soles_[0].max_y - soles_[0].min_y + soles_[1].max_y - soles_[1].min_y);
    result.foot_crossing = 0.5 * std::max(0.0, width - (mapped_[kLL].y() - mapped_[kRL].y()));
  }
  targets_ = params_.clamp_to_workspace ? reachable_ : mapped_;
  if (catching_up_) {
    // after resumeFrom(): every end-effector approaches its target at its speed limit
    bool caught_up = true;
    for (size_t l = 0; l < kLimbCount; ++l) {
      const double limit =
          (isLeg(static_cast<Limb>(l)) ? params_.foot_speed_limit : params_.hand_speed_limit) * dt;
      // planted feet (dynamic_stepping) stay off their targets by the pelvis shift: the hands
      // decide
      const bool decides = !(params_.dynamic_stepping && isLeg(static_cast<Limb>(l)));
      caught_up = caught_up && (!decides || (targets_[l] - previous_tips_[l]).norm() <=
                                                limit + params_.catch_up_tolerance);
      targets_[l] = limitStep(previous_tips_[l], targets_[l], limit);
    }
    if (caught_up) catching_up_ = false;
  }
  if (params_.postprocess) postprocessTargets(dt);
  int iterations = 0;
  q_frame_start_ = q_;  // the previous output
  const bool continues_output = !first_ik_frame_;
  for (size_t l = 0; l < kLimbCount; ++l) {
    const bool arm = !isLeg(static_cast<Limb>(l));
    iterations += solveLimb(l, arm ? params_.arm_ik : params_.leg_ik);
    if (arm && params_.arm_branch_seeds) iterations += trySeededBranches(l);
    if (arm && params_.limit_arm_joint_speed && !first_ik_frame_) limitArmJointSpeed(l, dt);
  }
  first_ik_frame_ = false;
  result.mapping_ms = millisecondsSince(start);

  // stabilization (2.4) and the independent check
  const Clock::time_point stabilization_start = Clock::now();
  const StabilizationState before = stabilizationState();
  iterations += stabilize(dt, result);
  result.stability = checkSupportStability(model_, data_, soles_, robot_support_, params_);
  if (!result.stability.stable && params_.retry_unstable)
    iterations += retryFromStableLegs(dt, before, result);
  if (result.stability.stable) {
    q_last_stable_ = q_;
    last_stable_support_ = robot_support_;
    last_stable_offset_ = robot_offset_;
  } else if (params_.hold_unstable) {
    q_ = q_last_stable_;
    robot_support_ = last_stable_support_;
    robot_offset_ = last_stable_offset_;
    result.robot_support = robot_support_;
    result.robot_offset = robot_offset_;
    result.held = true;
    if (params_.dynamic_stepping) offset_velocity_ = 0.0;  // the held pose does not move
    swing_down_ = robot_support_ == SupportMode::Double;
    forward();
    result.stability = checkSupportStability(model_, data_, soles_, robot_support_, params_);
  }
  {
    last_sole_centre_ = {soleCentre(0), soleCentre(1)};
    const Eigen::Vector3d d = last_sole_centre_[1] - last_sole_centre_[0];
    sole_difference_ = d - d.dot(ground_normal_) * ground_normal_;
  }
  for (size_t l = 0; l < kLimbCount; ++l) {
    previous_tips_[l] = tipPose(l).translation;
    result.error[l] = (previous_tips_[l] - mapped_[l]).norm();
    result.reachable_error[l] = (previous_tips_[l] - reachable_[l]).norm();
  }
  if (continues_output && dt > 0.0)
    for (Eigen::Index v = 0; v < q_.size(); ++v)
      if (model_.velocity_limits[v] > 0.0)
        result.joint_speed_ratio =
            std::max(result.joint_speed_ratio,
                     std::abs(q_[v] - q_frame_start_[v]) / (model_.velocity_limits[v] * dt));
  result.ik_iterations = iterations;
  result.stabilization_ms = millisecondsSince(stabilization_start);
  result.total_ms = millisecondsSince(start);
  result.cpu_ms = threadCpuMs() - cpu_start;
  return result;
}

// ---------------------------------------------------------------------------------------------

ImitationSummary summarize(const std::vector<FrameResult>& frames, double rate_hz) {
  ImitationSummary s;
  s.frames = frames.size();
  s.rate_hz = rate_hz;
  if (frames.empty()) return s;
  std::vector<double> total, cpu;
  total.reserve(frames.size());
  cpu.reserve(frames.size());
  double hand = 0.0, foot = 0.0, iters = 0.0;
  double hand_reachable = 0.0, foot_reachable = 0.0, hand_unreachable = 0.0, foot_unreachable = 0.0;
  double foot_crossing = 0.0;
  s.min_stability_margin_cm = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameResult& f = frames[i];
    total.push_back(f.total_ms);
    cpu.push_back(f.cpu_ms);
    s.mapping_mean_ms += f.mapping_ms;
    s.stabilization_mean_ms += f.stabilization_ms;
    hand += 0.5 * (f.error[0] + f.error[1]);
    foot += 0.5 * (f.error[2] + f.error[3]);
    hand_reachable += 0.5 * (f.reachable_error[0] + f.reachable_error[1]);
    foot_reachable += 0.5 * (f.reachable_error[2] + f.reachable_error[3]);
    hand_unreachable += 0.5 * (f.unreachable[0] + f.unreachable[1]);
    foot_unreachable += 0.5 * (f.unreachable[2] + f.unreachable[3]);
    foot_crossing += f.foot_crossing;
    iters += f.ik_iterations;
    s.ik_iters_max = std::max(s.ik_iters_max, f.ik_iterations);
    if (!f.stability.stable) ++s.unstable_frames;
    if (f.held) ++s.held_frames;
    if (f.retries > 0) ++s.retried_frames;
    if (f.legs_held) ++s.legs_held_frames;
    if (f.joint_speed_ratio > 1.0 + 1e-6) ++s.joint_speed_violation_frames;  // 1e-6: rounding
    s.max_joint_speed_ratio = std::max(s.max_joint_speed_ratio, f.joint_speed_ratio);
    s.min_stability_margin_cm = std::min(s.min_stability_margin_cm, 100.0 * f.stability.margin_m);
    if (i > 0 && f.robot_support != frames[i - 1].robot_support) ++s.support_changes;
    if (f.robot_support != SupportMode::Double) ++s.single_support_frames;
  }
  const double n = static_cast<double>(frames.size());
  s.mean_ms = std::accumulate(total.begin(), total.end(), 0.0) / n;
  s.mapping_mean_ms /= n;
  s.stabilization_mean_ms /= n;
  s.hand_err_cm = 100.0 * hand / n;
  s.foot_err_cm = 100.0 * foot / n;
  s.hand_err_reachable_cm = 100.0 * hand_reachable / n;
  s.foot_err_reachable_cm = 100.0 * foot_reachable / n;
  s.hand_unreachable_cm = 100.0 * hand_unreachable / n;
  s.foot_unreachable_cm = 100.0 * foot_unreachable / n;
  s.foot_crossing_cm = 100.0 * foot_crossing / n;
  s.ik_iters_mean = iters / n;
  std::sort(total.begin(), total.end());
  const auto percentile = [&](double p) {
    const auto k = static_cast<size_t>(std::ceil(p * n)) - 1;
    return total[std::min(k, total.size() - 1)];
  };
  s.cpu_mean_ms = std::accumulate(cpu.begin(), cpu.end(), 0.0) / n;
  std::sort(cpu.begin(), cpu.end());
  s.cpu_p99_ms = cpu[std::min(static_cast<size_t>(std::ceil(0.99 * n)) - 1, cpu.size() - 1)];
  s.cpu_max_ms = cpu.back();
  s.p50_ms = percentile(0.5);
  s.p99_ms = percentile(0.99);
  s.max_ms = total.back();
  return s;
}

}  // namespace mobimo::imitation
