// Independent path validation.
#include <mobimo/core/chain.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/plan/path_validator.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mobimo::plan {

BaseBounds sceneBaseBounds(const scene::Scene& scene) {
  return {scene.bounds_min, scene.bounds_max};
}

PathValidation validatePath(const core::Model& model, const collision::CollisionWorld& world,
                            const std::string& ee_link,
                            const std::optional<TaskConstraint>& constraint,
                            const std::vector<Eigen::VectorXd>& path,
                            const PathValidationOptions& options) {
  PathValidation out;
  if (path.empty()) {
    out.reason = "empty path";
    return out;
  }
  if (!(options.resolution > 0))
    throw std::invalid_argument("path validation: the resolution must be positive");
  collision::CollisionWorld w = world;
  core::Data data(model);
  const core::Chain chain(model, model.frames.front().name, ee_link);
  core::ChainData chain_data(chain);
  const int nq = model.nq;
  std::vector<bool> circular(static_cast<std::size_t>(nq));
  for (int k = 0; k < nq; ++k)
    circular[static_cast<std::size_t>(k)] =
        model.upper_limits[k] - model.lower_limits[k] >= 2 * std::numbers::pi - 1e-6;
  // Base bodies: every ancestor joint and their own prismatic, so their world origin moves with
  // the joints along fixed world axes; each is bounded along the world axes its joints move.
  struct BaseBody {
    std::size_t body;
    std::string joint;
    std::array<bool, 3> axes{};
  };
  std::vector<BaseBody> base_bodies;
  if (options.base_bounds) {
    core::forwardKinematics(model, data, model.neutralConfiguration());
    for (std::size_t b = 1; b < model.bodies.size(); ++b) {
      bool prismatic_only = true;
      for (int p = static_cast<int>(b); p > 0; p = model.bodies[static_cast<std::size_t>(p)].parent)
        if (model.bodies[static_cast<std::size_t>(p)].type != core::JointType::Prismatic)
          prismatic_only = false;
      if (!prismatic_only) continue;
      BaseBody base{b, model.bodies[b].joint_name, {}};
      for (int p = static_cast<int>(b); p > 0;
           p = model.bodies[static_cast<std::size_t>(p)].parent) {
        const Eigen::Vector3d axis =
            data.body_poses[static_cast<std::size_t>(p)].rotation.col(2);  // joint axes are z
        for (int k = 0; k < 3; ++k)
          if (std::abs(axis[k]) > 1e-9) base.axes[static_cast<std::size_t>(k)] = true;
      }
      base_bodies.push_back(base);
    }
  }
  out.min_displacement.setConstant(std::numeric_limits<double>::infinity());
  out.max_displacement.setConstant(-std::numeric_limits<double>::infinity());
  static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

  const auto check = [&](Eigen::VectorXd q, int segment) -> bool {
    ++out.states_checked;
    for (int k = 0; k < nq; ++k) {
      const double lo = model.lower_limits[k], hi = model.upper_limits[k];
      if (circular[static_cast<std::size_t>(k)]) {
        q[k] = lo + std::fmod(std::fmod(q[k] - lo, hi - lo) + (hi - lo), hi - lo);
      } else if (q[k] < lo - 1e-9 || q[k] > hi + 1e-9) {
        out.reason = "joint limit " + model.variable_names[static_cast<std::size_t>(k)];
        out.first_invalid_segment = segment;
        return false;
      }
    }
    core::forwardKinematics(model, data, q);
    for (const BaseBody& base : base_bodies) {
      const Eigen::Vector3d& p = data.body_poses[base.body].translation;
      for (int k = 0; k < 3; ++k)
        if (base.axes[static_cast<std::size_t>(k)] && (p[k] < options.base_bounds->min[k] - 1e-9 ||
                                                       p[k] > options.base_bounds->max[k] + 1e-9)) {
          out.reason = "base bounds " + base.joint;
          out.first_invalid_segment = segment;
          return false;
        }
    }
    w.update(data);
    if (w.inCollision()) {
      out.reason = "collision";
      const std::vector<collision::CollisionPair> pairs = w.collidingPairs();
      if (!pairs.empty()) out.colliding_pair = pairs.front().first + " - " + pairs.front().second;
      out.first_invalid_segment = segment;
      return false;
    }
    if (constraint && constraint->any()) {
      const core::Transform ee = core::chainForwardKinematics(chain, chain_data, chain.gather(q));
      const core::Vector6d dx = taskDisplacement(constraint->frame, ee);
      out.min_displacement = out.min_displacement.cwiseMin(dx);
      out.max_displacement = out.max_displacement.cwiseMax(dx);
      for (int i = 0; i < 6; ++i) {
        if (!constraint->t_cc[static_cast<std::size_t>(i)]) continue;
        const double excess = std::max(constraint->lower[i] - dx[i], dx[i] - constraint->upper[i]);
        out.max_constraint_violation = std::max(out.max_constraint_violation, excess);
        if (excess > options.constraint_tolerance) {
          out.reason = std::string("bound ") + names[i];
          out.first_invalid_segment = segment;
          return false;
        }
      }
    }
    return true;
  };

  if (!check(path.front(), 0)) return out;
  for (std::size_t i = 1; i < path.size(); ++i) {
    Eigen::VectorXd d = path[i] - path[i - 1];
    for (int k = 0; k < nq; ++k)
      if (circular[static_cast<std::size_t>(k)])
        d[k] = std::remainder(d[k], model.upper_limits[k] - model.lower_limits[k]);
    const int steps = std::max(1, static_cast<int>(std::ceil(d.norm() / options.resolution)));
    for (int s = 1; s <= steps; ++s)
      if (!check(path[i - 1] + d * (static_cast<double>(s) / steps), static_cast<int>(i - 1)))
        return out;
  }
  out.valid = true;
  return out;
}

}  // namespace mobimo::plan
