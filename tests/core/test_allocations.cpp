// Hot paths allocate nothing: the C allocator (malloc and its family, which libstdc++'s operator
// new and Eigen's heap matrices both use) is interposed in this test executable by counting
// versions, and FK, Jacobians, stability, manipulability and every IK solver run with the counter
// armed.
#include <gtest/gtest.h>
#include <mobimo/core/ik.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/manipulability.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/core/stability.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "test_ik_common.hpp"

#include "../support/counting_allocator.hpp"

namespace mobimo::core {
namespace {

using test_support::AllocationCounter;

void runEverySolver(const ik_test::TestArm& arm, std::uint64_t seed) {
  if (!test_support::kCountsAllocations) GTEST_SKIP() << "AddressSanitizer owns malloc";
  const Chain& chain = *arm.chain;
  const int n = chain.dof();
  // setup may allocate
  ChainData data(chain);
  IkWorkspace ws(chain, seed);
  std::mt19937_64 rng(seed);
  std::vector<IkTask> tasks;
  std::vector<Eigen::VectorXd> seeds;
  for (int t = 0; t < 40; ++t) {
    const Transform tip =
        chainForwardKinematics(chain, data, ik_test::randomConfiguration(chain, rng));
    tasks.push_back(IkTask::pose(tip));
    tasks.push_back(IkTask::position(tip.translation));
    tasks.push_back(IkTask::positionAxis(tip.translation, tip.rotation.col(2)));
    tasks.push_back(IkTask::masked(tip, kTaskPosition | kTaskYaw));
    tasks.push_back(IkTask::masked(tip, kTaskZ | kTaskRoll | kTaskPitch, TaskAxes::Target));
  }
  for (size_t t = 0; t < tasks.size(); ++t)
    seeds.push_back(ik_test::randomConfiguration(chain, rng));
  WeightedDlsParams weighted;
  weighted.joint_weights = Eigen::VectorXd::LinSpaced(n, 0.5, 1.5);
  weighted.max_iterations = 100;
  WeightedDlsParams unweighted;
  unweighted.max_iterations = 100;
  DlsParams predictive = DlsParams::toTolerance(200);
  predictive.predictive_weighting = true;
  Eigen::VectorXd q(n), qdot(n);
  Vector6d twist = Vector6d::Constant(0.01);

  AllocationCounter counter;
  int converged = 0;
  for (size_t t = 0; t < tasks.size(); ++t) {
    q = seeds[t];
    converged += solveExact(chain, data, ws, tasks[t], q).converged();
    q = seeds[t];
    solveDls(chain, data, ws, tasks[t], q, DlsParams::arm());
    q = seeds[t];
    solveDls(chain, data, ws, tasks[t], q, predictive);
    q = seeds[t];
    solveWeightedDls(chain, data, ws, tasks[t], q, weighted);
    q = seeds[t];
    solveWeightedDls(chain, data, ws, tasks[t], q, unweighted);
    weightedDlsVelocity(chain, data, ws, tasks[t], twist, seeds[t], weighted, qdot);
    dlsStep(chain, data, ws, tasks[t], seeds[t], DlsParams{}, qdot);
  }
  EXPECT_EQ(counter.count(), 0) << "allocations during " << tasks.size() << " x 7 solves on "
                                << chain.rootName() << " -> " << chain.tipName();
  EXPECT_GT(converged, static_cast<int>(tasks.size()) * 9 / 10);
}

TEST(IkAllocations, CounterSeesOperatorNewMallocAndEigen) {
  if (!test_support::kCountsAllocations) GTEST_SKIP() << "AddressSanitizer owns malloc";
  AllocationCounter counter;
  void* p = ::operator new(64);  // a direct call cannot be elided
  ::operator delete(p);
  EXPECT_EQ(counter.count(), 1);
  void* volatile c = std::malloc(32);
  std::free(c);
  EXPECT_EQ(counter.count(), 2);
  Eigen::VectorXd heap(100);  // Eigen allocates through std::malloc, not operator new
  heap.setLinSpaced(0.0, 1.0);
  volatile double sum = heap.sum();
  EXPECT_EQ(counter.count(), 3) << sum;
}

TEST(IkAllocations, NoneDuringSolvesOnTheLwr) {
  runEverySolver(ik_test::loadLwr(), 1);
}

TEST(IkAllocations, NoneDuringSolvesOnTheNaoArm) {
  const std::optional<ik_test::TestArm> arm = ik_test::loadNaoRightArm();
  ASSERT_TRUE(arm) << "models/nao.urdf is part of the repository";
  runEverySolver(*arm, 2);
}

}  // namespace
}  // namespace mobimo::core

namespace mobimo::core {
namespace {

TEST(Allocations, KinematicsStabilityAndManipulabilityAllocateNothing) {
  if (!test_support::kCountsAllocations) GTEST_SKIP() << "AddressSanitizer owns malloc";
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";
  const Model model = buildModelFromUrdfFile(urdf);
  const std::vector<Sole> soles = resolveSoles(model, loadSemanticDescriptionFor(urdf).soles);
  ASSERT_EQ(soles.size(), 2u);
  Data data(model);
  const Chain chain(model, "r_sole", "r_gripper");
  ChainData chain_data(chain);
  Matrix6Xd jacobian(6, model.nq);
  Eigen::Matrix3Xd com_jacobian(3, model.nq);
  std::mt19937_64 rng(5);
  std::vector<Eigen::VectorXd> configs;
  for (int i = 0; i < 50; ++i) configs.push_back(0.3 * Eigen::VectorXd::Random(model.nq));
  std::vector<Eigen::VectorXd> chain_configs;
  for (const auto& q : configs) chain_configs.push_back(chain.gather(q));
  double sink = 0.0;
  const AllocationCounter counter;
  for (size_t i = 0; i < configs.size(); ++i) {
    forwardKinematics(model, data, configs[i]);
    updateFramePoses(model, data);
    computeFrameJacobian(model, data, model.frameIndex("r_gripper"), jacobian);
    computeFrameJacobian(model, data, 3, jacobian, JacobianAxes::Local);
    computeCenterOfMassJacobian(model, data, com_jacobian);
    sink += centerOfMass(model, data).x();
    sink += checkStaticStability(model, data, soles, 0.01).margin_m;
    chainForwardKinematics(chain, chain_data, chain_configs[i]);
    sink += yoshikawaManipulability(chainJacobian(chain, chain_data));
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace mobimo::core

namespace {

TEST(Allocations, TheCounterSeesAnAllocation) {
  if (!mobimo::test_support::kCountsAllocations) GTEST_SKIP() << "AddressSanitizer owns malloc";
  const mobimo::test_support::AllocationCounter counter;
  auto vector = std::make_unique<std::vector<double>>(100);
  EXPECT_GE(counter.count(), 2);  // the vector object and its buffer
  EXPECT_EQ(vector->size(), 100u);
}

}  // namespace
