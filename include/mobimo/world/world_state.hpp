#pragma once
// The mutable state of a world that the skills change: object poses and holders, the object in
// the gripper, fill levels, doors, the robot's base pose and arm. The description it refers to
// stays immutable and shared.
#include <mobimo/world/world.hpp>

#include <memory>
#include <optional>

namespace mobimo::world {

struct ObjectState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] centre of the geometry, world
  double yaw = 0.0;                                    ///< [rad]
  std::string on;       ///< holder: furniture, vase, person or the robot's name when attached
  std::string surface;  ///< support surface of a furniture holder
  std::string content;  ///< drink, "" when empty
  double fill = 0.0;    ///< [0, 1]
};

class WorldState {
 public:
  /// The initial state of `description` (throws std::invalid_argument when it is null).
  explicit WorldState(std::shared_ptr<const WorldDescription> description);

  const WorldDescription& description() const { return *description_; }
  std::shared_ptr<const WorldDescription> sharedDescription() const { return description_; }

  /// Object state by name; throws std::invalid_argument naming an unknown object.
  const ObjectState& object(std::string_view name) const;
  ObjectState& object(std::string_view name);
  const std::vector<ObjectState>& objects() const { return objects_; }

  /// Door state by door name; throws std::invalid_argument on an unknown door.
  bool doorOpen(std::string_view door) const;
  void setDoorOpen(std::string_view door, bool open);
  const std::vector<bool>& doors() const { return door_open_; }

  /// The object in the gripper, if any. attach() sets `on` to the robot's name.
  const std::optional<std::string>& attached() const { return attached_; }
  void attach(std::string_view object);
  /// Put the attached object down at `position`/`yaw` on `holder` (`surface` for furniture).
  void detach(const Eigen::Vector3d& position, double yaw, std::string_view holder,
              std::string_view surface = "");

  /// True base pose (x, y, yaw) [m, m, rad] of the simulation.
  Eigen::Vector3d base_pose = Eigen::Vector3d::Zero();
  /// Arm joint positions (dim = description().robot.travel_pose.size()).
  Eigen::VectorXd arm;
  /// What the robot last approached ("" after a move), the knowledge base's `at`.
  std::string at;
  /// Simulated time [s] (skills advance it).
  double time_s = 0.0;

 private:
  std::shared_ptr<const WorldDescription> description_;
  std::vector<ObjectState> objects_;
  std::vector<bool> door_open_;
  std::optional<std::string> attached_;
};

}  // namespace mobimo::world
