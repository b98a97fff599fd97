#pragma once
// Data: per-query buffers for one Model, allocated once. One Data per thread.
#include <mobimo/core/model.hpp>

namespace mobimo::core {

struct Data {
  explicit Data(const Model& model);

  std::vector<Transform> body_poses;   ///< dim bodies: world pose of each body frame (after FK)
  std::vector<Transform> frame_poses;  ///< dim frames: world pose of each frame (updateFramePoses)
  Matrix6Xd jacobian;                  ///< 6 x nq scratch for frame Jacobians
  Eigen::Matrix3Xd com_jacobian;       ///< 3 x nq scratch for the CoM Jacobian
  Eigen::VectorXd q;                   ///< dim nq: configuration of the last FK call
};

}  // namespace mobimo::core
