#include <mobimo/collision/urdf_geometry.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/reach/reach_robot.hpp>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

namespace mobimo::reach {
namespace {

core::SemanticDescription semanticFromText(const std::string& text) {
  if (text.empty()) return {};
  char path[] = "/tmp/mobimo_srdf_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) throw std::runtime_error("cannot create a temporary file for the SRDF");
  close(fd);
  {
    std::ofstream out(path);
    out << text;
  }
  core::SemanticDescription semantic;
  try {
    semantic = core::loadSemanticDescription(path);
  } catch (...) {
    std::filesystem::remove(path);
    throw;
  }
  std::filesystem::remove(path);
  return semantic;
}

bool contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// Lowest common ancestor of two bodies.
int commonAncestor(const core::Model& model, int a, int b) {
  int c = a;
  while (!model.isAncestor(c, b)) c = model.bodies[static_cast<size_t>(c)].parent;
  return c;
}

// A frame attached to a body: the link that is the child of the body's joint.
std::string primaryFrame(const core::Model& model, int body) {
  const std::string& joint = model.bodies[static_cast<size_t>(body)].joint_name;
  for (const core::Frame& f : model.frames)
    if (f.body == body && f.parent_joint == joint) return f.name;
  for (const core::Frame& f : model.frames)
    if (f.body == body) return f.name;
  throw std::invalid_argument("no frame on body of joint '" + joint + "'");
}

}  // namespace

ReachWorkspace::ReachWorkspace(const ReachRobot& robot)
    : data(robot.model()),
      chain_data(robot.chain()),
      chain_ik(robot.chain()),
      world(robot.world()),
      body_poses(robot.model().bodies.size()) {
  if (robot.swingChain()) {
    swing_data = std::make_unique<core::ChainData>(*robot.swingChain());
    swing_ik = std::make_unique<core::IkWorkspace>(*robot.swingChain());
  }
  if (robot.base_chain_) {
    base_data = std::make_unique<core::ChainData>(*robot.base_chain_);
    base_ik = std::make_unique<core::IkWorkspace>(*robot.base_chain_);
  }
}

ReachRobot::ReachRobot(const ReachabilityMap& map)
    : map_(map), model_(core::buildModelFromUrdfString(map.urdf_text, map.urdf_path)) {
  if (!map.robot_name.empty() && map.robot_name != model_.name)
    throw std::invalid_argument("map robot '" + map.robot_name + "' does not match its URDF ('" +
                                model_.name + "')");
  const core::SemanticDescription semantic = semanticFromText(map.srdf_text);
  root_frame_ = model_.frameIndex(map.root);
  model_.frameIndex(map.tip);
  locked_ = map.locked;

  const int root_body = model_.frames[static_cast<size_t>(root_frame_)].body;
  std::unique_ptr<core::Chain> chain;
  if (map.mode == ReachMode::DoubleSupport) {
    std::string swing = map.swing_sole;
    if (swing.empty()) {
      for (const core::SoleRectangle& s : semantic.soles)
        if (s.link != map.root) swing = s.link;
      if (swing.empty())
        throw std::invalid_argument(
            "double-support mode needs a second sole (<sole> in the SRDF) besides the root '" +
            map.root + "'");
    }
    const int swing_frame = model_.frameIndex(swing);
    const int lca =
        commonAncestor(model_, root_body, model_.frames[static_cast<size_t>(swing_frame)].body);
    swing_root_name_ = primaryFrame(model_, lca);
    // Variables shared by the sampled chain and the swing leg (a coupled hip joint) are frozen.
    for (int pass = 0; pass < 2; ++pass) {
      const core::Chain main(model_, map.root, map.tip, locked_);
      const core::Chain leg(model_, swing_root_name_, swing, locked_);
      for (const int v : leg.variables())
        if (contains(main.variables(), v))
          locked_.push_back(model_.variable_names[static_cast<size_t>(v)]);
    }
    chain_ = std::make_unique<core::Chain>(model_, map.root, map.tip, locked_);
    swing_chain_ = std::make_unique<core::Chain>(model_, swing_root_name_, swing, locked_);
    loop_chain_ = std::make_unique<core::Chain>(model_, map.root, swing, locked_);
    if (swing_chain_->dof() == 0) throw std::invalid_argument("swing leg has no free joint");
    const core::Chain support(model_, map.root, swing_root_name_, locked_);
    split_ = support.dof();
    for (int i = 0; i < split_; ++i)
      if (!contains(support.variables(), chain_->variables()[static_cast<size_t>(i)]))
        throw std::invalid_argument("chain " + map.root + " -> " + map.tip +
                                    " does not pass through the swing-leg branch point '" +
                                    swing_root_name_ + "'");
    // the soles and the support polygon in the root frame (both soles flat)
    std::vector<Eigen::Vector2d> corners;
    for (const core::SoleRectangle& s : semantic.soles) {
      if (s.link != map.root && s.link != swing) continue;
      const core::Transform pose =
          s.link == map.root ? core::Transform::identity() : map.swing_offset;
      for (const double x : {s.min_x, s.max_x})
        for (const double y : {s.min_y, s.max_y}) {
          const Eigen::Vector3d p = pose * Eigen::Vector3d(x, y, 0.0);
          corners.emplace_back(p.x(), p.y());
        }
    }
    if (corners.size() != 8)
      throw std::invalid_argument("double-support mode needs sole rectangles for '" + map.root +
                                  "' and '" + swing + "' in the SRDF");
    polygon_ = core::convexHull(corners);
  } else {
    chain_ = std::make_unique<core::Chain>(model_, map.root, map.tip, locked_);
    split_ = chain_->dof() / 2;
  }
  if (chain_->dof() == 0)
    throw std::invalid_argument("chain " + map.root + " -> " + map.tip + " has no free joint");
  for (const core::ChainElement& e : chain_->elements()) {
    if (e.column < split_) {
      if (split_elements_ != static_cast<int>(&e - chain_->elements().data()))
        throw std::invalid_argument("chain joints of the two sampling parts interleave");
      ++split_elements_;
    }
  }

  // stance frame: rigid with the root
  stance_name_ = map.stance_frame;
  if (stance_name_.empty())
    stance_name_ =
        map.mode == ReachMode::DoubleSupport ? map.root : primaryFrame(model_, root_body);
  stance_frame_ = model_.frameIndex(stance_name_);
  if (model_.frames[static_cast<size_t>(stance_frame_)].body != root_body)
    throw std::invalid_argument("stance frame '" + stance_name_ +
                                "' is not rigidly attached to the root '" + map.root + "'");
  stance_in_root_ = model_.frames[static_cast<size_t>(root_frame_)].placement.inverse() *
                    model_.frames[static_cast<size_t>(stance_frame_)].placement;

  rest_q_ = model_.clampToLimits(Eigen::VectorXd::Zero(model_.nq));
  // base joints: between the model root and the stance frame, not used by the chains
  {
    std::string model_root;
    for (const core::Frame& f : model_.frames)
      if (f.body == 0 && f.parent_joint.empty()) model_root = f.name;
    if (!model_root.empty()) {
      auto base = std::make_unique<core::Chain>(model_, model_root, stance_name_);
      bool disjoint = base->dof() > 0;
      for (const int v : base->variables()) {
        if (contains(chain_->variables(), v)) disjoint = false;
        if (swing_chain_ && contains(swing_chain_->variables(), v)) disjoint = false;
      }
      if (disjoint) base_chain_ = std::move(base);
    }
  }

  world_ = std::make_unique<collision::CollisionWorld>(
      model_,
      collision::readUrdfCollisionGeometryFromString(
          map.urdf_text, std::filesystem::path(map.urdf_path).parent_path().string(),
          map.urdf_path),
      semantic);
  if (!map.grids.empty()) buildTables();
}

ReachRobot::~ReachRobot() = default;

void ReachRobot::describe(ReachabilityMap& map) const {
  map.robot_name = model_.name;
  map.joint_names = chain_->jointNames();
  map.split = split_;
  map.stance_frame = stance_name_;
  map.stance_in_root = stance_in_root_;
  map.swing_root = swing_root_name_;
  map.locked = locked_;
  map.swing_joint_names.clear();
  if (swing_chain_) {
    map.swing_joint_names = swing_chain_->jointNames();
    map.swing_sole = swing_chain_->tipName();
  }
}

std::uint64_t ReachRobot::sizeA() const {
  return a_radix_.empty() ? 1 : a_radix_.back();
}
std::uint64_t ReachRobot::sizeB() const {
  return b_radix_.empty() ? 1 : b_radix_.back();
}

void ReachRobot::buildTables() {
  const int n = chain_->dof();
  if (static_cast<int>(map_.grids.size()) != n || static_cast<int>(map_.joint_names.size()) != n)
    throw std::invalid_argument("map has " + std::to_string(map_.grids.size()) +
                                " joint grids, chain " + map_.root + " -> " + map_.tip + " has " +
                                std::to_string(n) + " joints");
  for (int i = 0; i < n; ++i)
    if (map_.joint_names[static_cast<size_t>(i)] != chain_->jointNames()[static_cast<size_t>(i)])
      throw std::invalid_argument("map joint '" + map_.joint_names[static_cast<size_t>(i)] +
                                  "' does not match the chain joint '" +
                                  chain_->jointNames()[static_cast<size_t>(i)] + "'");
  if (map_.split != split_) throw std::invalid_argument("map split does not match the chain");
  a_radix_.assign(1, 1);
  b_radix_.assign(1, 1);
  for (int i = 0; i < n; ++i) {
    auto& radix = i < split_ ? a_radix_ : b_radix_;
    radix.push_back(radix.back() * map_.grids[static_cast<size_t>(i)].size());
  }
  const std::size_t ns = map_.swing_joint_names.size();
  if (map_.a_swing.size() != map_.a_samples.size() * ns)
    throw std::invalid_argument("map swing-leg table has the wrong size");
  core::ChainData cd(*chain_);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  a_tables_.resize(map_.a_samples.size());
  for (std::size_t a = 0; a < map_.a_samples.size(); ++a) {
    if (map_.a_samples[a] >= sizeA()) throw std::invalid_argument("map part-A index out of range");
    q.setZero();
    decodeA(map_.a_samples[a], q);
    core::chainForwardKinematics(*chain_, cd, q);
    a_tables_[a] = split_elements_ > 0 ? cd.element_poses[static_cast<size_t>(split_elements_ - 1)]
                                       : core::Transform::identity();
  }
  b_tables_.resize(sizeB());
  for (std::uint64_t b = 0; b < sizeB(); ++b) {
    q.setZero();
    decodeB(b, q);
    const core::Transform tip = core::chainForwardKinematics(*chain_, cd, q);
    const core::Transform s = split_elements_ > 0
                                  ? cd.element_poses[static_cast<size_t>(split_elements_ - 1)]
                                  : core::Transform::identity();
    b_tables_[b] = s.inverse() * tip;
  }
}

void ReachRobot::decodeA(std::uint64_t linear, Eigen::VectorXd& q) const {
  for (int i = 0; i < split_; ++i) {
    const auto& grid = map_.grids[static_cast<size_t>(i)];
    q[i] = grid[linear % grid.size()];
    linear /= grid.size();
  }
}

void ReachRobot::decodeB(std::uint64_t linear, Eigen::VectorXd& q) const {
  for (int i = split_; i < chain_->dof(); ++i) {
    const auto& grid = map_.grids[static_cast<size_t>(i)];
    q[i] = grid[linear % grid.size()];
    linear /= grid.size();
  }
}

Eigen::VectorXd ReachRobot::chainValues(std::uint64_t a_linear, std::uint64_t b_linear) const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(chain_->dof());
  decodeA(a_linear, q);
  decodeB(b_linear, q);
  return q;
}

core::Transform ReachRobot::tipInRoot(std::size_t e) const {
  return a_tables_[map_.entry_a[e]] * b_tables_[map_.entry_b[e]];
}

Eigen::VectorXd ReachRobot::wholeBody(const Eigen::VectorXd& chain_q,
                                      const Eigen::VectorXd& swing_q) const {
  Eigen::VectorXd q = rest_q_;
  chain_->scatter(chain_q, q);
  if (swing_chain_ && swing_q.size() == swing_chain_->dof()) swing_chain_->scatter(swing_q, q);
  return q;
}

Eigen::VectorXd ReachRobot::wholeBody(std::size_t e) const {
  const std::uint32_t a = map_.entry_a[e];
  const Eigen::VectorXd chain_q = chainValues(map_.a_samples[a], map_.entry_b[e]);
  const std::size_t ns = map_.swing_joint_names.size();
  Eigen::VectorXd swing(static_cast<Eigen::Index>(ns));
  for (std::size_t j = 0; j < ns; ++j)
    swing[static_cast<Eigen::Index>(j)] = map_.a_swing[a * ns + j];
  return wholeBody(chain_q, swing);
}

bool ReachRobot::placeBase(Eigen::VectorXd& q, const core::Transform& stance_world) const {
  if (!base_chain_) return false;
  core::ChainData cd(*base_chain_);
  core::IkWorkspace ws(*base_chain_);
  Eigen::VectorXd qb = base_chain_->gather(q);
  const core::IkTask task = core::IkTask::masked(
      stance_world, core::kTaskX | core::kTaskY | core::kTaskYaw, core::TaskAxes::Root);
  core::ExactIkParams params;
  params.max_restarts = 10;
  core::solveExact(*base_chain_, cd, ws, task, qb, params);
  base_chain_->scatter(qb, q);
  return true;
}

core::Transform ReachRobot::modelRootInWorld(const Eigen::VectorXd& q,
                                             const core::Transform& stance_world) const {
  core::Data data(model_);
  core::forwardKinematics(model_, data, q);
  const core::Transform stance = core::framePose(model_, data, stance_frame_);
  return stance_world * stance.inverse();
}

std::unique_ptr<ReachWorkspace> ReachRobot::makeWorkspace() const {
  return std::make_unique<ReachWorkspace>(*this);
}

bool ReachRobot::closeSwingLeg(ReachWorkspace& ws, Eigen::VectorXd& q, int restarts,
                               std::uint64_t ik_seed) const {
  if (!swing_chain_) return true;
  core::forwardKinematics(model_, ws.data, q);
  const core::Transform root = core::framePose(model_, ws.data, root_frame_);
  const core::Transform lca = core::framePose(model_, ws.data, model_.frameIndex(swing_root_name_));
  const core::Transform target = (root.inverse() * lca).inverse() * map_.swing_offset;
  Eigen::VectorXd qs = swing_chain_->gather(q);
  ws.swing_ik->seed(ik_seed);
  core::ExactIkParams params;
  params.position_tolerance = 1e-4;
  params.orientation_tolerance = 1e-3;
  params.max_restarts = restarts;
  params.max_iterations = 30;
  const core::IkResult r = core::solveExact(*swing_chain_, *ws.swing_data, *ws.swing_ik,
                                            core::IkTask::pose(target), qs, params);
  if (!r.converged()) return false;
  swing_chain_->scatter(qs, q);
  return true;
}

bool ReachRobot::isStable(ReachWorkspace& ws, const Eigen::VectorXd& q) const {
  if (map_.mode != ReachMode::DoubleSupport) return true;
  core::forwardKinematics(model_, ws.data, q);
  const core::Transform root = core::framePose(model_, ws.data, root_frame_);
  const Eigen::Vector3d com = root.inverse() * core::centerOfMass(model_, ws.data);
  return core::signedDistance(polygon_, com.head<2>()) >= map_.stability_margin;
}

ReachRobot::CheckResult ReachRobot::checkChain(ReachWorkspace& ws, const Eigen::VectorXd& chain_q,
                                               const Eigen::VectorXd* swing_seed,
                                               const core::Transform& stance_world,
                                               bool scene) const {
  CheckResult result;
  result.q = wholeBody(chain_q, swing_seed ? *swing_seed : Eigen::VectorXd());
  if (swing_chain_ && !closeSwingLeg(ws, result.q, 8, 0x5eed)) {
    result.reason = "swing";
    return result;
  }
  if (!isStable(ws, result.q)) {
    result.reason = "stability";
    return result;
  }
  placeBase(result.q, stance_world);
  core::forwardKinematics(model_, ws.data, result.q);
  ws.world.update(ws.data);
  if (map_.self_collision && ws.world.inSelfCollision()) {
    result.reason = "collision";
    return result;
  }
  if (scene && !ws.world.objectNames().empty()) {
    const core::Transform place = modelRootInWorld(result.q, stance_world);
    for (std::size_t b = 0; b < ws.body_poses.size(); ++b)
      ws.body_poses[b] = place * ws.data.body_poses[b];
    ws.world.update(ws.body_poses);
    if (ws.world.inCollision(collision::CheckScope::Environment)) {
      result.reason = "collision";
      return result;
    }
  }
  result.valid = true;
  return result;
}

ReachRobot::CheckResult ReachRobot::reachTarget(ReachWorkspace& ws, const core::Transform& target,
                                                const Eigen::VectorXd& seed, int restarts,
                                                const core::Transform& stance_world,
                                                bool scene) const {
  CheckResult result;
  if (!swing_chain_) {
    Eigen::VectorXd q = chain_->gather(seed);
    core::ExactIkParams params;
    params.max_restarts = restarts;
    params.position_tolerance = 1e-5;
    params.orientation_tolerance = 1e-4;
    ws.chain_ik.seed(0x72656163ULL);
    const core::IkResult r = core::solveExact(*chain_, ws.chain_data, ws.chain_ik,
                                              core::IkTask::pose(target), q, params);
    if (!r.converged()) {
      result.q = wholeBody(q, Eigen::VectorXd());
      result.reason = "ik";
      result.position_error_m = r.position_error_m;
      result.orientation_error_rad = r.orientation_error_rad;
      return result;
    }
    result = checkChain(ws, q, nullptr, stance_world, scene);
    result.position_error_m = r.position_error_m;
    result.orientation_error_rad = r.orientation_error_rad;
    return result;
  }
  // Double support: the tip task and the swing-sole closure solved together (damped
  // Gauss-Newton over the chain and swing-leg joints), so that the feet stay where they are.
  std::vector<int> vars = chain_->variables();
  for (const int v : swing_chain_->variables())
    if (!contains(vars, v)) vars.push_back(v);
  const auto m = static_cast<Eigen::Index>(vars.size());
  const auto column = [&](int v) {
    return static_cast<Eigen::Index>(std::find(vars.begin(), vars.end(), v) - vars.begin());
  };
  core::ChainData loop_data(*loop_chain_);
  std::mt19937_64 rng(0x6c6f6f70ULL);
  std::uniform_real_distribution<double> noise(-0.3, 0.3);
  Eigen::MatrixXd jac(12, m);
  Eigen::VectorXd error(12);
  const auto evaluate = [&](const Eigen::VectorXd& q, bool with_jacobian) {
    const core::Transform tip =
        core::chainForwardKinematics(*chain_, ws.chain_data, chain_->gather(q));
    const core::Transform sole =
        core::chainForwardKinematics(*loop_chain_, loop_data, loop_chain_->gather(q));
    error.head<6>() = core::poseError(target, tip);
    error.tail<6>() = core::poseError(map_.swing_offset, sole);
    if (!with_jacobian) return;
    jac.setZero();
    const core::Matrix6Xd& j1 = core::chainJacobian(*chain_, ws.chain_data);
    for (int c = 0; c < chain_->dof(); ++c)
      jac.block<6, 1>(0, column(chain_->variables()[static_cast<size_t>(c)])) = j1.col(c);
    const core::Matrix6Xd& j2 = core::chainJacobian(*loop_chain_, loop_data);
    for (int c = 0; c < loop_chain_->dof(); ++c)
      jac.block<6, 1>(6, column(loop_chain_->variables()[static_cast<size_t>(c)])) = j2.col(c);
  };
  const auto converged = [&] {
    return error.head<3>().norm() < 1e-5 && error.segment<3>(3).norm() < 1e-4 &&
           error.segment<3>(6).norm() < 1e-4 && error.tail<3>().norm() < 1e-3;
  };
  Eigen::VectorXd best = seed;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt <= restarts; ++attempt) {
    Eigen::VectorXd q = seed;
    if (attempt > 0)
      for (const int v : vars)
        q[v] = std::clamp(seed[v] + noise(rng), model_.lower_limits[v], model_.upper_limits[v]);
    double lambda = 1e-3;
    evaluate(q, true);
    double cost = error.squaredNorm();
    for (int it = 0; it < 100 && !converged(); ++it) {
      const Eigen::MatrixXd normal =
          jac.transpose() * jac + lambda * Eigen::MatrixXd::Identity(m, m);
      const Eigen::VectorXd dx = normal.ldlt().solve(jac.transpose() * error);
      Eigen::VectorXd trial = q;
      for (Eigen::Index i = 0; i < m; ++i) {
        const int v = vars[static_cast<size_t>(i)];
        trial[v] = std::clamp(q[v] + dx[i], model_.lower_limits[v], model_.upper_limits[v]);
      }
      evaluate(trial, false);
      const double trial_cost = error.squaredNorm();
      if (trial_cost < cost) {
        q = trial;
        cost = trial_cost;
        lambda = std::max(1e-9, lambda / 3.0);
        evaluate(q, true);
      } else {
        lambda *= 4.0;
        evaluate(q, true);
        if (lambda > 1e6) break;
      }
    }
    evaluate(q, false);
    if (cost < best_cost) {
      best_cost = cost;
      best = q;
    }
    if (!converged()) continue;
    const Eigen::VectorXd chain_q = chain_->gather(q), swing_q = swing_chain_->gather(q);
    result = checkChain(ws, chain_q, &swing_q, stance_world, scene);
    result.position_error_m = error.head<3>().norm();
    result.orientation_error_rad = error.segment<3>(3).norm();
    if (result.valid) return result;
  }
  if (!result.reason[0]) {
    result.q = best;
    result.reason = "ik";
  }
  return result;
}

}  // namespace mobimo::reach
