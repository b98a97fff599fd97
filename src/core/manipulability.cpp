#include <mobimo/core/manipulability.hpp>

#include <Eigen/LU>
#include <cmath>

namespace mobimo::core {

double yoshikawaManipulability(const Eigen::Ref<const Eigen::MatrixXd>& jacobian) {
  const Eigen::Index m = jacobian.rows(), n = jacobian.cols();
  double det = 0.0;
  if (m == 6 && n >= 6) {
    // the common case stays on the stack
    Matrix6d jjt;
    jjt.noalias() = jacobian * jacobian.transpose();
    det = jjt.determinant();
  } else if (m <= n) {
    det = (jacobian * jacobian.transpose()).determinant();
  } else {
    det = (jacobian.transpose() * jacobian).determinant();
  }
  return det > 0.0 ? std::sqrt(det) : 0.0;
}

}  // namespace mobimo::core
