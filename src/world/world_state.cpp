#include <mobimo/world/world_state.hpp>

#include <stdexcept>
#include <utility>

namespace mobimo::world {

WorldState::WorldState(std::shared_ptr<const WorldDescription> description)
    : description_(std::move(description)) {
  if (!description_) throw std::invalid_argument("WorldState: no world description");
  for (const Object& o : description_->objects)
    objects_.push_back({o.position, o.yaw, o.on, o.surface, o.content, o.fill});
  for (const Door& d : description_->doors) door_open_.push_back(d.open);
  base_pose = description_->robot.pose;
  arm = description_->robot.travel_pose;
}

const ObjectState& WorldState::object(std::string_view name) const {
  const int i = description_->objectIndex(name);
  if (i < 0) throw std::invalid_argument("unknown object '" + std::string(name) + "'");
  return objects_[static_cast<std::size_t>(i)];
}

ObjectState& WorldState::object(std::string_view name) {
  return const_cast<ObjectState&>(std::as_const(*this).object(name));
}

namespace {
std::size_t doorIndex(const WorldDescription& w, std::string_view door) {
  for (std::size_t i = 0; i < w.doors.size(); ++i)
    if (w.doors[i].name == door) return i;
  throw std::invalid_argument("unknown door '" + std::string(door) + "'");
}
}  // namespace

bool WorldState::doorOpen(std::string_view door) const {
  return door_open_[doorIndex(*description_, door)];
}

void WorldState::setDoorOpen(std::string_view door, bool open) {
  door_open_[doorIndex(*description_, door)] = open;
}

void WorldState::attach(std::string_view name) {
  if (attached_) throw std::invalid_argument("the gripper already holds '" + *attached_ + "'");
  ObjectState& o = object(name);
  o.on = description_->robot.name;
  o.surface.clear();
  attached_ = std::string(name);
}

void WorldState::detach(const Eigen::Vector3d& position, double yaw, std::string_view holder,
                        std::string_view surface) {
  if (!attached_) throw std::invalid_argument("the gripper holds nothing");
  ObjectState& o = object(*attached_);
  o.position = position;
  o.yaw = yaw;
  o.on = std::string(holder);
  o.surface = std::string(surface);
  attached_.reset();
}

}  // namespace mobimo::world
