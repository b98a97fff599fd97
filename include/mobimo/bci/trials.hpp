#pragma once
// Trials cut from a continuous recording at its cue annotations: the task name is the label,
// the window starts `start_s` after the cue.
#include <vector>

#include <Eigen/Core>

#include "mobimo/bci/signal.hpp"

namespace mobimo::bci {

struct TrialWindow {
  double start_s = 0.5;   ///< after the cue (the ERD needs about half a second)
  double length_s = 3.5;  ///< to the end of a 4-s task
};

struct Trials {
  std::vector<Eigen::MatrixXf> x;  ///< channels x samples each
  std::vector<int> y;              ///< MentalTask index
  std::size_t size() const { return y.size(); }
};

/// Every annotation naming a mental task (taskName) whose window lies inside the recording.
/// Throws std::invalid_argument when there is none.
Trials cutTrials(const Recording& recording, const TrialWindow& window);

/// Concatenation (sessions, subjects).
void append(Trials& into, const Trials& more);

}  // namespace mobimo::bci
