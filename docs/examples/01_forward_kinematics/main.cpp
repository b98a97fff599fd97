// Example 1: load the NAO, compute the right gripper in the torso frame at the zero pose and
// with the elbow bent, and its Jacobian. Prints numbers you can check by hand against
// models/nao.urdf (torso -> r_gripper at q = 0 is (0.2187, -0.113, 0.08787) m).
#include <mobimo/core/chain.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/manipulability.hpp>

#include <iostream>

int main(int argc, char** argv) {
  const std::string urdf = argc > 1 ? argv[1] : std::string(MOBIMO_MODELS_DIR) + "/nao.urdf";
  const mobimo::core::Model model = mobimo::core::buildModelFromUrdfFile(urdf);
  const mobimo::core::Chain arm(model, "torso", "r_gripper", {"RHand"});
  mobimo::core::ChainData data(arm);

  Eigen::VectorXd q = Eigen::VectorXd::Zero(arm.dof());
  const mobimo::core::Transform& zero = mobimo::core::chainForwardKinematics(arm, data, q);
  std::cout << "r_gripper at q=0: " << zero.translation.transpose() << "\n";

  q[3] = 1.0;  // RElbowRoll
  const mobimo::core::Transform& bent = mobimo::core::chainForwardKinematics(arm, data, q);
  const auto& jacobian = mobimo::core::chainJacobian(arm, data);
  std::cout << "r_gripper with elbow bent: " << bent.translation.transpose() << "\n"
            << "manipulability (position rows): "
            << mobimo::core::yoshikawaManipulability(jacobian.topRows(3)) << "\n";
  return 0;
}
