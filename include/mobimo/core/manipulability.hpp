#pragma once
// Yoshikawa manipulability w = sqrt(det(J J^T)) (seed Eq. 4.5).
#include <mobimo/core/se3.hpp>

namespace mobimo::core {

/// Manipulability of a task Jacobian (m x n). For m <= n: sqrt(det(J J^T)); for m > n:
/// sqrt(det(J^T J)). 0 at singular configurations.
double yoshikawaManipulability(const Eigen::Ref<const Eigen::MatrixXd>& jacobian);

}  // namespace mobimo::core
