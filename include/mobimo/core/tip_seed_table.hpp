#pragma once
// Seeds for a local IK in the right branch: configurations on a grid over a chain's joint box,
// with their tip positions, and the seeds whose tips lie nearest to a target.
//
// Why: Levenberg-Marquardt or DLS started from the previous frame's configuration stays in its
// branch. When the target moves out of that branch's reach (an arm hanging at its shoulder
// limit while the hand target rises in front), the local solver stops at a limit far from the
// nearest reachable point; a seed whose tip is already near the target starts it in the basin
// of a better answer. Built once per chain (milliseconds); a lookup scans the table (no
// allocation) and costs ~2 ns per seed.
#include <mobimo/core/chain.hpp>

#include <span>
#include <vector>

namespace mobimo::core {

class TipSeedTable {
 public:
  /// `samples_per_joint` grid values per chain variable, spread evenly over its limits
  /// (midpoints of equal cells; unlimited revolute joints: one turn). Throws
  /// std::invalid_argument for samples_per_joint < 1, a prismatic variable without limits, or a
  /// table beyond `max_entries`.
  TipSeedTable(const Chain& chain, int samples_per_joint, std::size_t max_entries = 1'000'000);

  int dof() const { return dof_; }
  std::size_t size() const { return tips_.size(); }
  /// Chain configuration of seed `index` (dim dof()).
  Eigen::Map<const Eigen::VectorXd> configuration(std::size_t index) const {
    return {configurations_.data() + index * static_cast<std::size_t>(dof_), dof_};
  }
  const Eigen::Vector3d& tip(std::size_t index) const { return tips_[index]; }

  /// Writes the indices of the out.size() seeds whose tips are nearest to `target` (root frame
  /// [m]) into `out`, nearest first. out.size() <= size(). No allocation.
  void nearest(const Eigen::Vector3d& target, std::span<std::size_t> out) const;

 private:
  int dof_ = 0;
  std::vector<double> configurations_;  ///< size() x dof, row by row
  std::vector<Eigen::Vector3d> tips_;
};

}  // namespace mobimo::core
