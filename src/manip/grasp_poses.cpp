#include <mobimo/core/model.hpp>
#include <mobimo/manip/grasp_poses.hpp>

#include <random>

namespace mobimo::manip {

std::vector<GraspPose> sampleGrasps(const Eigen::Vector3d& object_center, double height,
                                    const Eigen::Matrix3d& tip_rotation,
                                    const GraspSampling& sampling) {
  std::vector<GraspPose> out;
  const Eigen::Vector3d approach = tip_rotation.col(2);  // the tip moves along its z to grasp
  const int levels = std::max(1, sampling.heights);
  for (int level = 0; level < levels; ++level) {
    const double fraction =
        levels == 1 ? (sampling.low + sampling.high) / 2
                    : sampling.low + (sampling.high - sampling.low) * level / (levels - 1);
    const Eigen::Vector3d point = object_center + Eigen::Vector3d(0, 0, (fraction - 0.5) * height);
    for (const double distance : sampling.approach_distances) {
      GraspPose g;
      g.grasp = {tip_rotation, point};
      g.approach = {tip_rotation, point - distance * approach};
      g.object_in_tip =
          g.grasp.inverse() * core::Transform{Eigen::Matrix3d::Identity(), object_center};
      out.push_back(g);
    }
  }
  return out;
}

PlacementProbe::PlacementProbe(const collision::Shape& shape)
    : model_(std::make_unique<core::Model>(core::buildModelFromUrdfString(
          "<robot name='probe'><link name='probe'/></robot>", "<placement probe>"))),
      world_(std::make_unique<collision::CollisionWorld>(
          *model_, std::vector<collision::LinkGeometry>{collision::LinkGeometry{
                       "probe", {{shape, core::Transform::identity()}}}})) {}

PlacementProbe::~PlacementProbe() = default;

bool PlacementProbe::isFree(const core::Transform& pose, const std::string& ignore) {
  const core::Transform poses[1] = {pose};
  world_->update(poses);
  if (!world_->inEnvironmentCollision()) return true;
  if (ignore.empty()) return false;
  for (const auto& pair : world_->collidingPairs(collision::CheckScope::Environment))
    if (pair.second != ignore) return false;
  return true;
}

std::vector<Eigen::Vector3d> samplePlacements(PlacementProbe& probe, const Surface& surface,
                                              double height, int count, std::uint64_t seed,
                                              double margin, const std::string& ignore) {
  std::vector<Eigen::Vector3d> out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  const Eigen::Vector2d half_free = (surface.size / 2).array() - margin;
  if ((half_free.array() < 0).any()) return out;
  for (int draw = 0; draw < 50 * count && static_cast<int>(out.size()) < count; ++draw) {
    const Eigen::Vector3d local(2 * half_free.x() * unit(rng), 2 * half_free.y() * unit(rng),
                                height / 2 + 0.002);
    const Eigen::Vector3d p = surface.pose * local;
    if (probe.isFree({Eigen::Matrix3d::Identity(), p}, ignore)) out.push_back(p);
  }
  return out;
}

}  // namespace mobimo::manip
