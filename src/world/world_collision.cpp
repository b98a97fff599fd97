#include <mobimo/world/world_collision.hpp>

#include "obstacles.hpp"

namespace mobimo::world {

void addEnvironment(collision::CollisionWorld& world, const WorldState& state,
                    const CollisionParams& params) {
  detail::ObstacleFilter filter;
  filter.objects = params.objects;
  filter.persons = params.persons;
  // one environment object per name (a shelf is one object of several boxes)
  std::vector<std::string> names;
  std::vector<std::vector<collision::PlacedShape>> shapes;
  for (const detail::Obstacle& o : detail::obstaclesOf(state, filter)) {
    auto it = std::find(names.begin(), names.end(), o.name);
    if (it == names.end()) {
      names.push_back(o.name);
      shapes.emplace_back();
      it = names.end() - 1;
    }
    shapes[static_cast<std::size_t>(it - names.begin())].push_back({o.shape, o.pose});
  }
  for (std::size_t i = 0; i < names.size(); ++i) world.addObject(names[i], shapes[i]);
}

collision::CollisionWorld buildCollisionWorld(const WorldState& state, const core::Model& model,
                                              const CollisionParams& params) {
  collision::CollisionWorld world =
      collision::CollisionWorld::fromUrdfFile(model, state.description().robot.urdf);
  addEnvironment(world, state, params);
  if (const auto& held = state.attached()) {
    const Object* o = state.description().findObject(*held);
    world.attachObject(o->name, params.tool_link, o->geometry, params.attached_in_tool);
  }
  return world;
}

}  // namespace mobimo::world
