#include <mobimo/core/tip_seed_table.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace mobimo::core {

TipSeedTable::TipSeedTable(const Chain& chain, int samples_per_joint, std::size_t max_entries)
    : dof_(chain.dof()) {
  if (samples_per_joint < 1)
    throw std::invalid_argument("TipSeedTable: samples_per_joint must be >= 1");
  double entries = 1.0;
  for (int k = 0; k < dof_; ++k) entries *= samples_per_joint;
  if (entries > static_cast<double>(max_entries))
    throw std::invalid_argument("TipSeedTable: " + std::to_string(samples_per_joint) + "^" +
                                std::to_string(dof_) + " seeds exceed the limit of " +
                                std::to_string(max_entries));
  Eigen::VectorXd lower = chain.lowerLimits(), upper = chain.upperLimits();
  for (int k = 0; k < dof_; ++k) {
    if (std::isfinite(lower[k]) && std::isfinite(upper[k])) continue;
    for (const ChainElement& element : chain.elements())
      if (element.column == k && element.type != JointType::Revolute)
        throw std::invalid_argument("TipSeedTable: prismatic joint '" +
                                    chain.jointNames()[static_cast<std::size_t>(k)] +
                                    "' has no limits");
    lower[k] = -std::numbers::pi;
    upper[k] = std::numbers::pi;
  }
  const auto count = static_cast<std::size_t>(entries);
  configurations_.resize(count * static_cast<std::size_t>(dof_));
  tips_.resize(count);
  ChainData data(chain);
  Eigen::VectorXd q(dof_);
  std::vector<int> digit(static_cast<std::size_t>(dof_), 0);
  for (std::size_t index = 0; index < count; ++index) {
    for (int k = 0; k < dof_; ++k)
      q[k] = lower[k] +
             (upper[k] - lower[k]) * (digit[static_cast<std::size_t>(k)] + 0.5) / samples_per_joint;
    std::copy(q.data(), q.data() + dof_, configurations_.data() + index * dof_);
    tips_[index] = chainForwardKinematics(chain, data, q).translation;
    for (std::size_t k = 0; k < digit.size(); ++k) {  // next grid point (odometer)
      if (++digit[k] < samples_per_joint) break;
      digit[k] = 0;
    }
  }
}

void TipSeedTable::nearest(const Eigen::Vector3d& target, std::span<std::size_t> out) const {
  if (out.size() > tips_.size())
    throw std::invalid_argument("TipSeedTable::nearest: asked for " + std::to_string(out.size()) +
                                " seeds of " + std::to_string(tips_.size()));
  if (out.empty()) return;
  // insertion into a short sorted list of the best so far
  constexpr std::size_t kMaxCount = 64;
  if (out.size() > kMaxCount)
    throw std::invalid_argument("TipSeedTable::nearest: at most 64 seeds per lookup");
  double best[kMaxCount];
  std::size_t filled = 0;
  for (std::size_t index = 0; index < tips_.size(); ++index) {
    const double distance = (tips_[index] - target).squaredNorm();
    if (filled == out.size() && distance >= best[filled - 1]) continue;
    std::size_t at = filled < out.size() ? filled++ : filled - 1;
    while (at > 0 && best[at - 1] > distance) {
      best[at] = best[at - 1];
      out[at] = out[at - 1];
      --at;
    }
    best[at] = distance;
    out[at] = index;
  }
}

}  // namespace mobimo::core
