#pragma once
// The collision world of a world state: the robot's geometry (URDF + SRDF) and, as environment
// objects, every wall, closed door, furniture part, free-standing object and person; the object
// in the gripper is attached to the tool link.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/world/world_state.hpp>

namespace mobimo::world {

struct CollisionParams {
  bool objects = true;  ///< transportable objects (not the attached one)
  bool persons = true;
  std::string tool_link = "tcp";  ///< link the attached object hangs from
  /// Pose of the attached object's frame in the tool link (default: centred 0.05 m beyond it).
  core::Transform attached_in_tool{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.05)};
};

/// Environment object names: walls, doors ("door:<name>" when closed), furniture and its parts
/// share the furniture name, objects and persons their names.
collision::CollisionWorld buildCollisionWorld(const WorldState& state, const core::Model& model,
                                              const CollisionParams& params = {});

/// Add the environment of `state` to an existing collision world (no robot changes).
void addEnvironment(collision::CollisionWorld& world, const WorldState& state,
                    const CollisionParams& params = {});

}  // namespace mobimo::world
