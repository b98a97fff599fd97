#include <mobimo/core/nearest_reachable.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace mobimo::core {

Eigen::VectorXd tipLipschitzConstants(const Chain& chain) {
  const std::vector<ChainElement>& elements = chain.elements();
  const std::size_t count = elements.size();
  // later_lengths[k]: summed lengths of the offsets from element k + 1 on (and the tip's)
  std::vector<double> later_lengths(count + 1, 0.0);
  for (std::size_t k = count; k-- > 0;) {
    const Eigen::Vector3d& next =
        k + 1 < count ? elements[k + 1].fixed.translation : chain.tipFixed().translation;
    later_lengths[k] = next.norm() + (k + 1 < count ? later_lengths[k + 1] : 0.0);
  }
  Eigen::VectorXd lipschitz = Eigen::VectorXd::Zero(chain.dof());
  for (std::size_t k = 0; k < count; ++k) {
    const ChainElement& element = elements[k];
    double radius = 1.0;  // prismatic: the tip moves as far as the joint
    if (element.type == JointType::Revolute) {
      const Eigen::Vector3d& next =
          k + 1 < count ? elements[k + 1].fixed.translation : chain.tipFixed().translation;
      const double rest = k + 1 < count ? later_lengths[k + 1] : 0.0;
      radius = next.head<2>().norm() + rest;
    }
    lipschitz[element.column] += std::abs(element.scale) * radius;
  }
  return lipschitz;
}

NearestReachableWorkspace::NearestReachableWorkspace(const Chain& chain)
    : lipschitz(tipLipschitzConstants(chain)),
      single_element(static_cast<std::size_t>(chain.dof()), -1),
      ik(chain),
      centre(chain.dof()),
      refined(chain.dof()),
      half(chain.dof()),
      step(chain.dof()),
      gradient(chain.dof()),
      linear(3, chain.dof()) {
  std::vector<int> uses(static_cast<std::size_t>(chain.dof()), 0);
  for (std::size_t i = 0; i < chain.elements().size(); ++i) {
    const auto k = static_cast<std::size_t>(chain.elements()[i].column);
    ++uses[k];
    single_element[k] = static_cast<int>(i);
  }
  second_order = true;
  for (std::size_t k = 0; k < uses.size(); ++k)
    if (uses[k] != 1) {
      single_element[k] = -1;
      second_order = false;
    }
  // The pivot: the first joint's origin, fixed in the root frame. Revolute elements right after
  // it with no offset turn about the same point (a shoulder's pitch and roll).
  const std::vector<ChainElement>& elements = chain.elements();
  bool simple = !elements.empty() && elements[0].type == JointType::Revolute;
  for (const ChainElement& element : elements)
    if (single_element[static_cast<std::size_t>(element.column)] < 0) simple = false;
  if (simple) {
    pivot_elements = 1;
    while (pivot_elements < elements.size() &&
           elements[pivot_elements].type == JointType::Revolute &&
           elements[pivot_elements].fixed.translation.norm() == 0.0)
      ++pivot_elements;
  }
  inner_variable.assign(static_cast<std::size_t>(chain.dof()), true);
  for (std::size_t i = 0; i < pivot_elements; ++i)
    inner_variable[static_cast<std::size_t>(elements[i].column)] = false;
}

namespace {

bool heapOrder(const NearestReachableWorkspace::Entry& a,
               const NearestReachableWorkspace::Entry& b) {
  return a.lower > b.lower;  // std heap functions keep the largest first: invert for a min-heap
}

}  // namespace

NearestReachableResult nearestReachablePosition(const Chain& chain, ChainData& data,
                                                NearestReachableWorkspace& ws,
                                                const Eigen::Vector3d& target,
                                                const NearestReachableParams& params,
                                                const Eigen::VectorXd* warm_start) {
  const int n = chain.dof();
  if (ws.lipschitz.size() != n)
    throw std::invalid_argument("nearestReachablePosition: workspace built for another chain");
  if (!target.allFinite())
    throw std::invalid_argument("nearestReachablePosition: target must be finite");
  if (warm_start != nullptr && warm_start->size() != n)
    throw std::invalid_argument("nearestReachablePosition: warm start has dimension " +
                                std::to_string(warm_start->size()) + ", chain has " +
                                std::to_string(n));
  if (!(params.tolerance >= 0.0) || params.max_boxes < 1)
    throw std::invalid_argument("NearestReachableParams: tolerance >= 0 and max_boxes >= 1");

  ws.heap.clear();
  ws.free_boxes.clear();
  ws.bounds.clear();
  const std::size_t stride = 3 * static_cast<std::size_t>(n);
  auto allocate = [&]() -> std::uint32_t {
    if (!ws.free_boxes.empty()) {
      const std::uint32_t box = ws.free_boxes.back();
      ws.free_boxes.pop_back();
      return box;
    }
    ws.bounds.resize(ws.bounds.size() + stride);
    return static_cast<std::uint32_t>(ws.bounds.size() / stride - 1);
  };
  auto lowerOf = [&](std::uint32_t box) { return ws.bounds.data() + stride * box; };
  auto upperOf = [&](std::uint32_t box) { return ws.bounds.data() + stride * box + n; };
  auto spreadOf = [&](std::uint32_t box) { return ws.bounds.data() + stride * box + 2 * n; };

  NearestReachableResult result;
  result.q = Eigen::VectorXd::Zero(n);
  result.upper_m = std::numeric_limits<double>::infinity();
  const IkTask task = IkTask::position(target);
  const Eigen::VectorXd& chain_lower = chain.lowerLimits();
  const Eigen::VectorXd& chain_upper = chain.upperLimits();

  // the root box: the joint limits (unlimited revolute joints: one turn around zero)
  const std::uint32_t root = allocate();
  for (int k = 0; k < n; ++k) {
    double lo = chain_lower[k], hi = chain_upper[k];
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      bool revolute = false;
      for (const ChainElement& element : chain.elements())
        if (element.column == k) revolute = element.type == JointType::Revolute;
      if (!revolute)
        throw std::invalid_argument("nearestReachablePosition: prismatic joint '" +
                                    chain.jointNames()[static_cast<std::size_t>(k)] +
                                    "' has no limits");
      lo = -0.5 * params.unlimited_revolute_range;
      hi = 0.5 * params.unlimited_revolute_range;
    }
    lowerOf(root)[k] = lo;
    upperOf(root)[k] = hi;
  }
  auto withinRoot = [&](const IkJointVector& q) {
    for (int k = 0; k < n; ++k)
      if (q[k] < lowerOf(root)[k] - 1e-12 || q[k] > upperOf(root)[k] + 1e-12) return false;
    return true;
  };
  // LM from q (a box centre or the warm start); keeps the result if it is closer
  auto refine = [&](const IkJointVector& start) {
    ws.refined = start;
    solveExact(chain, data, ws.ik, task, ws.refined, params.refine);
    ++result.refinements;
    const double distance =
        (chainForwardKinematics(chain, data, ws.refined).translation - target).norm();
    if (distance < result.upper_m && withinRoot(ws.refined)) {
      result.upper_m = distance;
      result.q = ws.refined;
    }
  };
  // Distance of the box centre and the box's lower bound, the largest of three valid bounds.
  // Changing the variables one at a time from the root outwards, variable k turns the tip on a
  // circle about its axis whose radius r_k depends only on the joints after it, which are
  // still at the centre c; the earlier changes only rotate that displacement. Hence
  //  (1) |tip(q) - tip(c)| <= sum_k 2 r_k sin(|s_k| h_k / 2)                      (first order);
  //  (2) |tip(q) - tip(c) - J(c) d| <= sum_k r_k (phi_k^2 / 2 + phi_k sum_{j<k} phi_j)
  //      with phi = |s| h, so |tip(q) - target| >= u.e - sum_k h_k |u.J_k| - that remainder
  //      for any unit u (e = tip(c) - target), u from a few projected-gradient steps on the
  //      box-constrained linear model                                            (second order);
  //  (3) the tip's distance from the pivot depends on the inner variables only.
  // Variables that drive several elements (mimic joints) use the static bound L_k h_k in (1)
  // and disable (2) and (3). The per-variable terms of (1) go to the box (split rule). A centre
  // that beats the best so far is refined afterwards.
  auto evaluate = [&](std::uint32_t box, double& lower) {
    double* spread_out = spreadOf(box);
    for (int k = 0; k < n; ++k) {
      const double lo = lowerOf(box)[k], hi = upperOf(box)[k];
      ws.centre[k] = 0.5 * (lo + hi);
      ws.half[k] = 0.5 * (hi - lo);
      spread_out[k] = ws.single_element[k] < 0 ? ws.lipschitz[k] * ws.half[k] : 0.0;
    }
    const Eigen::Vector3d tip = chainForwardKinematics(chain, data, ws.centre).translation;
    const std::vector<ChainElement>& elements = chain.elements();
    double remainder = 0.0, turned = 0.0;  // turned: sum of |s| h of the revolute joints so far
    for (std::size_t i = 0; i < elements.size(); ++i) {
      const ChainElement& element = elements[i];
      const int k = element.column;
      if (ws.single_element[k] != static_cast<int>(i)) continue;
      const double phi = std::abs(element.scale) * ws.half[k];
      if (element.type == JointType::Revolute) {
        const Transform& pose = data.element_poses[i];
        const Eigen::Vector3d arm = tip - pose.translation;
        const Eigen::Vector3d axis = pose.rotation.col(2);
        const double radius = (arm - arm.dot(axis) * axis).norm();
        spread_out[k] = 2.0 * radius * std::sin(0.5 * std::min(phi, std::numbers::pi));
        remainder += radius * (0.5 * phi * phi + phi * turned);
        turned += phi;
      } else {
        spread_out[k] = phi;
        remainder += phi * turned;
      }
    }
    double spread = 0.0, inner_spread = 0.0;
    for (int k = 0; k < n; ++k) {
      spread += spread_out[k];
      if (ws.inner_variable[static_cast<std::size_t>(k)]) inner_spread += spread_out[k];
    }
    const Eigen::Vector3d error = tip - target;
    const double distance = error.norm();
    ++result.boxes;
    lower = distance - spread;
    if (ws.second_order) {
      ws.linear = chainJacobian(chain, data).topRows<3>();
      // the unit u: towards the linear model's nearest point of the box (projected gradient)
      ws.step.setZero();
      const double lipschitz_gradient = ws.linear.squaredNorm();
      Eigen::Vector3d residual = error;
      if (lipschitz_gradient > 0.0) {
        for (int iteration = 0; iteration < 12; ++iteration) {
          ws.gradient.noalias() = ws.linear.transpose() * residual;
          for (int k = 0; k < n; ++k)
            ws.step[k] = std::clamp(ws.step[k] - ws.gradient[k] / lipschitz_gradient, -ws.half[k],
                                    ws.half[k]);
          residual = error + ws.linear * ws.step;
        }
      }
      for (const Eigen::Vector3d& candidate : {error, residual}) {
        const double norm = candidate.norm();
        if (!(norm > 1e-15)) continue;
        const Eigen::Vector3d u = candidate / norm;
        double linear_lower = u.dot(error);
        for (int k = 0; k < n; ++k) linear_lower -= ws.half[k] * std::abs(u.dot(ws.linear.col(k)));
        lower = std::max(lower, linear_lower - remainder);
      }
    }
    if (ws.pivot_elements > 0) {
      const Eigen::Vector3d& pivot = data.element_poses[0].translation;
      const double pivot_to_tip = (tip - pivot).norm();
      const double pivot_to_target = (target - pivot).norm();
      lower = std::max({lower, pivot_to_target - (pivot_to_tip + inner_spread),
                        (pivot_to_tip - inner_spread) - pivot_to_target});
    }
    lower = std::max(0.0, lower);
    if (distance < result.upper_m) {
      result.upper_m = distance;
      result.q = ws.centre;
      refine(ws.centre);
    }
  };

  if (warm_start != nullptr) {
    ws.centre = *warm_start;
    for (int k = 0; k < n; ++k)
      ws.centre[k] = std::clamp(ws.centre[k], lowerOf(root)[k], upperOf(root)[k]);
    refine(ws.centre);
  }
  double root_lower = 0.0;
  evaluate(root, root_lower);
  ws.heap.push_back({root_lower, root});

  // lowest bound of the boxes dropped because they could not improve the best by `tolerance`
  double pruned_lower = std::numeric_limits<double>::infinity();
  std::size_t pops = 0;
  while (!ws.heap.empty()) {
    const NearestReachableWorkspace::Entry top = ws.heap.front();
    if (top.lower >= result.upper_m - params.tolerance) break;
    if (result.boxes + 2 > params.max_boxes) break;
    std::pop_heap(ws.heap.begin(), ws.heap.end(), heapOrder);
    ws.heap.pop_back();
    // the most promising box's centre seeds a local solve now and then: box centres that
    // beat the best distance get rarer as it improves, and the upper bound only closes on
    // the global minimum through such solves
    if (++pops % 64 == 0) {
      for (int k = 0; k < n; ++k) ws.centre[k] = 0.5 * (lowerOf(top.box)[k] + upperOf(top.box)[k]);
      refine(ws.centre);
    }

    int split = 0;
    double widest = -1.0;
    for (int k = 0; k < n; ++k) {
      if (spreadOf(top.box)[k] > widest) {
        widest = spreadOf(top.box)[k];
        split = k;
      }
    }
    const std::uint32_t second = allocate();  // may move the pool: take pointers afterwards
    std::copy(lowerOf(top.box), lowerOf(top.box) + 2 * n, lowerOf(second));
    const double middle = 0.5 * (lowerOf(top.box)[split] + upperOf(top.box)[split]);
    upperOf(top.box)[split] = middle;
    lowerOf(second)[split] = middle;
    for (const std::uint32_t child : {top.box, second}) {
      double lower = 0.0;
      evaluate(child, lower);
      if (lower < result.upper_m - params.tolerance) {
        ws.heap.push_back({lower, child});
        std::push_heap(ws.heap.begin(), ws.heap.end(), heapOrder);
      } else {
        pruned_lower = std::min(pruned_lower, lower);
        ws.free_boxes.push_back(child);
      }
    }
  }
  const double open_lower =
      ws.heap.empty() ? std::numeric_limits<double>::infinity() : ws.heap.front().lower;
  result.lower_m = std::min({result.upper_m, pruned_lower, open_lower});
  result.converged = result.upper_m - result.lower_m <= params.tolerance;
  return result;
}

}  // namespace mobimo::core
