// FK, Jacobians, chains and CoM checked against KDL (kdl_parser on the same URDF), finite
// differences and an independent mass sum from urdfdom.
#include <mobimo/core/chain.hpp>
#include <mobimo/core/kinematics.hpp>

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>

#include "../support/random_configuration.hpp"
#include "kdl_peer.hpp"

#include <random>

using namespace mobimo;

namespace {

const std::string kNao = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";
const std::string kOmnirob = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";

using test_support::randomConfiguration;

double maxDifference(const core::Transform& a, const core::Transform& b) {
  return std::max((a.rotation - b.rotation).cwiseAbs().maxCoeff(),
                  (a.translation - b.translation).cwiseAbs().maxCoeff());
}

class RobotKinematics : public ::testing::TestWithParam<std::string> {};

TEST_P(RobotKinematics, EveryFramePoseAndJacobianEqualKdlAt1000Configurations) {
  const std::string urdf = GetParam();
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  core::Data data(model);
  const peers::KdlTree kdl(urdf, model);
  KDL::TreeFkSolverPos_recursive kdl_fk(kdl.tree());
  KDL::TreeJntToJacSolver kdl_jac(kdl.tree());
  const std::string root = kdl.tree().getRootSegment()->first;
  std::mt19937_64 rng(42);
  core::Matrix6Xd jacobian(6, model.nq);
  KDL::Jacobian kdl_jacobian(kdl.tree().getNrOfJoints());
  double worst_pose = 0.0, worst_jacobian = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    core::forwardKinematics(model, data, q);
    core::updateFramePoses(model, data);
    const KDL::JntArray kq = kdl.toKdl(q);
    for (size_t f = 0; f < model.frames.size(); ++f) {
      const std::string& name = model.frames[f].name;
      if (name == root) continue;
      KDL::Frame frame;
      ASSERT_GE(kdl_fk.JntToCart(kq, frame, name), 0) << name;
      worst_pose =
          std::max(worst_pose, maxDifference(data.frame_poses[f], peers::toTransform(frame)));
      if (trial % 10 != 0) continue;  // Jacobians of every frame at 100 configurations
      core::computeFrameJacobian(model, data, static_cast<int>(f), jacobian);
      ASSERT_GE(kdl_jac.JntToJac(kq, kdl_jacobian, name), 0) << name;
      core::Matrix6Xd expected = core::Matrix6Xd::Zero(6, model.nq);
      for (size_t j = 0; j < kdl.jointDrives().size(); ++j)
        expected.col(kdl.jointDrives()[j].first) +=
            kdl.jointDrives()[j].second * kdl_jacobian.data.col(static_cast<Eigen::Index>(j));
      worst_jacobian = std::max(worst_jacobian, (jacobian - expected).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_pose, 1e-9);
  EXPECT_LT(worst_jacobian, 1e-9);
}

TEST_P(RobotKinematics, JacobiansEqualFiniteDifferences) {
  const core::Model model = core::buildModelFromUrdfFile(GetParam());
  core::Data data(model), probe(model);
  std::mt19937_64 rng(7);
  core::Matrix6Xd jacobian(6, model.nq), local(6, model.nq);
  Eigen::Matrix3Xd com_jacobian(3, model.nq);
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    core::forwardKinematics(model, data, q);
    core::computeCenterOfMassJacobian(model, data, com_jacobian);
    for (size_t f = 0; f < model.frames.size(); ++f) {
      const int frame = static_cast<int>(f);
      core::computeFrameJacobian(model, data, frame, jacobian);
      core::computeFrameJacobian(model, data, frame, local, core::JacobianAxes::Local);
      const Eigen::Matrix3d r = core::framePose(model, data, frame).rotation;
      for (int i = 0; i < model.nq; ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        core::forwardKinematics(model, probe, qp);
        const core::Transform tp = core::framePose(model, probe, frame);
        const Eigen::Vector3d cp = core::centerOfMass(model, probe);
        core::forwardKinematics(model, probe, qm);
        const core::Transform tm = core::framePose(model, probe, frame);
        const Eigen::Vector3d cm = core::centerOfMass(model, probe);
        core::Vector6d numeric;
        numeric.head<3>() = (tp.translation - tm.translation) / (2 * h);
        numeric.tail<3>() = core::rotationError(tp.rotation, tm.rotation) / (2 * h);
        ASSERT_LT((jacobian.col(i) - numeric).cwiseAbs().maxCoeff(), 1e-6)
            << model.frames[f].name << " column " << i;
        ASSERT_LT((local.col(i).head<3>() - r.transpose() * numeric.head<3>()).norm(), 1e-6);
        ASSERT_LT((local.col(i).tail<3>() - r.transpose() * numeric.tail<3>()).norm(), 1e-6);
        if (f == 0) {
          ASSERT_LT((com_jacobian.col(i) - (cp - cm) / (2 * h)).norm(), 1e-7);
        }
      }
    }
  }
}

TEST_P(RobotKinematics, CenterOfMassEqualsIndependentMassSum) {
  const std::string urdf = GetParam();
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  core::Data data(model);
  const peers::KdlTree kdl(urdf, model);
  KDL::TreeFkSolverPos_recursive kdl_fk(kdl.tree());
  const urdf::ModelInterfaceSharedPtr parsed = urdf::parseURDFFile(urdf);
  ASSERT_TRUE(parsed);
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    core::forwardKinematics(model, data, q);
    const KDL::JntArray kq = kdl.toKdl(q);
    Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
    double mass = 0.0;
    for (const auto& [name, link] : parsed->links_) {
      if (!link->inertial) continue;
      KDL::Frame frame = KDL::Frame::Identity();
      if (name != kdl.tree().getRootSegment()->first) kdl_fk.JntToCart(kq, frame, name);
      const auto& p = link->inertial->origin.position;
      const KDL::Vector c = frame * KDL::Vector(p.x, p.y, p.z);
      weighted += link->inertial->mass * Eigen::Vector3d(c.x(), c.y(), c.z());
      mass += link->inertial->mass;
    }
    EXPECT_NEAR(model.total_mass, mass, 1e-12);
    EXPECT_LT((core::centerOfMass(model, data) - weighted / mass).norm(), 1e-12);
    const auto [sub_mass, sub_com] = core::subtreeCenterOfMass(model, data, 0);
    EXPECT_NEAR(sub_mass, mass, 1e-9);
    EXPECT_LT((sub_com - weighted / mass).norm(), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, RobotKinematics, ::testing::Values(kNao, kOmnirob),
                         [](const auto& param_info) {
                           return param_info.param.find("nao") != std::string::npos ? "nao"
                                                                                    : "omnirob";
                         });

struct ChainCase {
  std::string urdf, root, tip;
};

class ChainKinematics : public ::testing::TestWithParam<ChainCase> {};

TEST_P(ChainKinematics, PoseAndJacobianEqualKdlAndTheTree) {
  const ChainCase& c = GetParam();
  const core::Model model = core::buildModelFromUrdfFile(c.urdf);
  const core::Chain chain(model, c.root, c.tip);
  core::ChainData chain_data(chain);
  core::Data data(model);
  const peers::KdlChain kdl(c.urdf, model, chain);
  KDL::ChainFkSolverPos_recursive kdl_fk(kdl.chain());
  KDL::ChainJntToJacSolver kdl_jac(kdl.chain());
  KDL::Jacobian kdl_jacobian(kdl.chain().getNrOfJoints());
  KDL::JntArray kq;
  std::mt19937_64 rng(11);
  const int root = model.frameIndex(c.root), tip = model.frameIndex(c.tip);
  for (int trial = 0; trial < 1000; ++trial) {
    Eigen::VectorXd q = randomConfiguration(model, rng);
    const Eigen::VectorXd qc = chain.gather(q);
    const core::Transform pose = core::chainForwardKinematics(chain, chain_data, qc);
    const core::Matrix6Xd& jacobian = core::chainJacobian(chain, chain_data);
    kdl.toKdl(qc, kq);
    KDL::Frame frame;
    ASSERT_GE(kdl_fk.JntToCart(kq, frame), 0);
    ASSERT_LT(maxDifference(pose, peers::toTransform(frame)), 1e-9);
    ASSERT_GE(kdl_jac.JntToJac(kq, kdl_jacobian), 0);
    ASSERT_LT((jacobian - kdl.jacobianToChain(kdl_jacobian.data)).cwiseAbs().maxCoeff(), 1e-9);
    core::forwardKinematics(model, data, q);
    const core::Transform relative =
        core::framePose(model, data, root).inverse() * core::framePose(model, data, tip);
    ASSERT_LT(maxDifference(pose, relative), 1e-9);
  }
}

TEST_P(ChainKinematics, JacobianEqualsFiniteDifferences) {
  const ChainCase& c = GetParam();
  const core::Model model = core::buildModelFromUrdfFile(c.urdf);
  const core::Chain chain(model, c.root, c.tip);
  core::ChainData data(chain), probe(chain);
  std::mt19937_64 rng(5);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = chain.gather(randomConfiguration(model, rng));
    core::chainForwardKinematics(chain, data, q);
    const core::Matrix6Xd jacobian = core::chainJacobian(chain, data);
    for (int i = 0; i < chain.dof(); ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const core::Transform tp = core::chainForwardKinematics(chain, probe, qp);
      const core::Transform tm = core::chainForwardKinematics(chain, probe, qm);
      core::Vector6d numeric;
      numeric.head<3>() = (tp.translation - tm.translation) / (2 * h);
      numeric.tail<3>() = core::rotationError(tp.rotation, tm.rotation) / (2 * h);
      ASSERT_LT((jacobian.col(i) - numeric).cwiseAbs().maxCoeff(), 1e-6) << "column " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Chains, ChainKinematics,
    ::testing::Values(ChainCase{kNao, "torso", "r_gripper"}, ChainCase{kNao, "r_sole", "r_gripper"},
                      ChainCase{kNao, "r_sole", "l_sole"}, ChainCase{kNao, "l_gripper", "torso"},
                      ChainCase{kNao, "l_sole", "gaze"}, ChainCase{kOmnirob, "lwr_link_0", "tcp"},
                      ChainCase{kOmnirob, "world", "tcp"}, ChainCase{kOmnirob, "tcp", "base_link"}),
    [](const auto& param_info) {
      return std::string(param_info.param.urdf.find("nao") != std::string::npos ? "nao_"
                                                                                : "omnirob_") +
             param_info.param.root + "_to_" + param_info.param.tip;
    });

TEST(Chain, ReversedChainRunsThroughTheTorsoWithTheMimicJointSharingAVariable) {
  const core::Model model = core::buildModelFromUrdfFile(kNao);
  const core::Chain chain(model, "r_sole", "r_gripper");
  // RAnkleRoll, RAnklePitch, RKneePitch, RHipPitch, RHipRoll, RHipYawPitch (= LHipYawPitch),
  // then the five arm joints and RHand: 12 variables.
  ASSERT_EQ(chain.dof(), 12);
  EXPECT_EQ(chain.jointNames().front(), "RAnkleRoll");
  EXPECT_EQ(chain.jointNames()[5], "LHipYawPitch");
  EXPECT_EQ(chain.jointNames().back(), "RHand");
  const core::Chain legs(model, "r_sole", "l_sole");
  EXPECT_EQ(legs.dof(), 11);  // the hip yaw-pitch motor appears twice but is one variable
}

TEST(Model, FoldsFixedJointsAndResolvesMimics) {
  const core::Model model = core::buildModelFromUrdfFile(kNao);
  EXPECT_EQ(model.nq, 25);  // 26 URDF motors, RHipYawPitch mimics LHipYawPitch
  ASSERT_EQ(model.mimic_joints.size(), 1u);
  EXPECT_EQ(model.mimic_joints[0], "RHipYawPitch");
  EXPECT_EQ(model.variableIndex("RHipYawPitch"), model.variableIndex("LHipYawPitch"));
  EXPECT_NEAR(model.total_mass, 5.19535, 1e-5);
  EXPECT_EQ(model.bodies.size(), 27u);  // root + 26 moving joints
  // the sole is folded onto the ankle-roll body
  const core::Frame& sole = model.frames[static_cast<size_t>(model.frameIndex("l_sole"))];
  EXPECT_EQ(model.bodies[static_cast<size_t>(sole.body)].joint_name, "LAnkleRoll");
  const core::Model omnirob = core::buildModelFromUrdfFile(kOmnirob);
  EXPECT_EQ(omnirob.nq, 10);
  EXPECT_EQ(omnirob.variable_names.front(), "base_x");
  EXPECT_EQ(omnirob.variable_names.back(), "lwr_joint_7");
}

TEST(Model, FrameJacobianInAnotherFrameRotatesRows) {
  const core::Model model = core::buildModelFromUrdfFile(kNao);
  core::Data data(model);
  std::mt19937_64 rng(9);
  core::forwardKinematics(model, data, randomConfiguration(model, rng));
  const int hand = model.frameIndex("r_gripper"), torso = model.frameIndex("torso");
  core::Matrix6Xd world(6, model.nq), in_torso(6, model.nq);
  core::computeFrameJacobian(model, data, hand, world);
  core::computeFrameJacobianIn(model, data, hand, torso, in_torso);
  const Eigen::Matrix3d r = core::framePose(model, data, torso).rotation;
  EXPECT_LT((r * in_torso.topRows<3>() - world.topRows<3>()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((r * in_torso.bottomRows<3>() - world.bottomRows<3>()).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace

namespace {

TEST(Chain, LockedJointsAreFrozenAtZeroAndLeaveTheChain) {
  const core::Model model = core::buildModelFromUrdfFile(kNao);
  const core::Chain full(model, "r_sole", "r_gripper");
  const core::Chain arm(model, "r_sole", "r_gripper", {"RHand", "RHipYawPitch"});
  ASSERT_EQ(arm.dof(), full.dof() - 2);  // RHipYawPitch locks its master variable LHipYawPitch
  core::ChainData full_data(full), arm_data(arm);
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd q = randomConfiguration(model, rng);
    q[model.variableIndex("RHand")] = 0.0;
    q[model.variableIndex("LHipYawPitch")] = 0.0;
    const core::Transform a = core::chainForwardKinematics(full, full_data, full.gather(q));
    const core::Transform b = core::chainForwardKinematics(arm, arm_data, arm.gather(q));
    ASSERT_LT(maxDifference(a, b), 1e-12);
  }
  EXPECT_THROW(core::Chain(model, "r_sole", "r_gripper", {"NoSuchJoint"}), std::invalid_argument);
}

}  // namespace
