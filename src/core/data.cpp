#include <mobimo/core/data.hpp>

namespace mobimo::core {

Data::Data(const Model& model)
    : body_poses(model.bodies.size()),
      frame_poses(model.frames.size()),
      jacobian(Matrix6Xd::Zero(6, model.nq)),
      com_jacobian(Eigen::Matrix3Xd::Zero(3, model.nq)),
      q(Eigen::VectorXd::Zero(model.nq)) {}

}  // namespace mobimo::core
