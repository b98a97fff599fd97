#include <mobimo/imitation/robot_limbs.hpp>

#include <mobimo/core/kinematics.hpp>

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>

namespace mobimo::imitation {

RobotLimbs::RobotLimbs(const core::Model& model, const core::SemanticDescription& semantic,
                       const RobotImitationConfig& config)
    : model_(model), config_(config), data_(model) {
  const std::string where = config.source.empty() ? std::string("robot config") : config.source;
  const auto frame_index = [&](const std::string& name, const std::string& what) {
    const std::optional<int> f = model.findFrame(name);
    if (!f)
      throw ImitationError(where + ": " + what + " '" + name + "' is not a link of robot '" +
                           model.name + "'");
    return *f;
  };
  chains_.reserve(kLimbCount);
  for (std::size_t l = 0; l < kLimbCount; ++l) {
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
  for (std::size_t a = 0; a < kLimbCount; ++a)
    for (std::size_t b = a + 1; b < kLimbCount; ++b)
      for (const int v : chains_[a].variables())
        if (std::find(chains_[b].variables().begin(), chains_[b].variables().end(), v) !=
            chains_[b].variables().end())
          throw ImitationError(where + ": joint '" + model.variable_names[static_cast<size_t>(v)] +
                               "' is on both " + limbName(static_cast<Limb>(a)) + " and " +
                               limbName(static_cast<Limb>(b)) + " (lock it on one of them)");
  root_frame_ = model.frameIndex(config.limbs[0].root);
  for (std::size_t l = 0; l < kLimbCount; ++l) {
    chain_data_.emplace_back(chains_[l]);
    workspaces_.emplace_back(chains_[l]);
  }
  q_chain_.resize(core::kIkMaxDof);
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
  q_config_stance_ =
      config.stance.empty() ? q_config_reference_ : joint_values(config.stance, "stance");
  for (std::size_t l = 0; l < kLimbCount; ++l)
    base_frames_[l] = model.frameIndex(config.limbs[l].base);
  q_ = q_config_reference_;
}

Eigen::VectorBlock<Eigen::VectorXd> RobotLimbs::gatherLimb(std::size_t limb) {
  const auto& variables = chains_[limb].variables();
  const auto n = static_cast<Eigen::Index>(variables.size());
  auto qc = q_chain_.head(n);
  for (Eigen::Index i = 0; i < n; ++i) qc[i] = q_[variables[static_cast<size_t>(i)]];
  return qc;
}

void RobotLimbs::resetIkHistory() {
  for (auto& ws : workspaces_) ws.resetHistory();
}

}  // namespace mobimo::imitation
