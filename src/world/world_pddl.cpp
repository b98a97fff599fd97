#include <mobimo/world/world_pddl.hpp>

#include <map>
#include <sstream>

namespace mobimo::world {

std::string pddlProblem(const WorldState& state, const std::string& problem_name,
                        const std::string& domain, const std::string& goal,
                        const std::function<bool(const std::string&)>& known_type) {
  const auto known = [&](const std::string& type) { return !known_type || known_type(type); };
  const WorldDescription& w = state.description();
  std::ostringstream o;
  o << "; generated from the world " << w.name << " (" << w.source << ")\n"
    << "(define (problem " << problem_name << ")\n  (:domain " << domain << ")\n  (:objects";
  // objects grouped by type, in file order of first appearance
  std::vector<std::string> types;
  std::map<std::string, std::vector<std::string>> by_type;
  const auto declare = [&](const std::string& name, const std::string& type) {
    if (!by_type.count(type)) types.push_back(type);
    by_type[type].push_back(name);
  };
  for (const Furniture& f : w.furniture)
    if (known(f.type)) declare(f.name, f.type);
  for (const Object& ob : w.objects)
    if (known(ob.type)) declare(ob.name, ob.type);
  for (const std::string& type : types) {
    o << "\n   ";
    for (const std::string& name : by_type[type]) o << " " << name;
    o << " - " << type;
  }
  o << ")\n  (:init";
  for (const auto& [a, b] : w.connectedRooms())
    o << "\n    (connected " << a << " " << b << ") (connected " << b << " " << a << ")";
  for (const Furniture& f : w.furniture)
    if (known(f.type)) o << "\n    (= (in-room " << f.name << ") " << f.room << ")";
  const Room* robot_room = w.roomAt(state.base_pose.head<2>());
  o << "\n    (= (in-room " << w.robot.name << ") "
    << (robot_room ? robot_room->name : w.robot.room) << ")";
  if (!state.attached()) o << " (arm-empty " << w.robot.name << ")";
  if (!state.at.empty()) o << " (= (at " << w.robot.name << ") " << state.at << ")";
  for (const Person& p : w.persons) o << "\n    (= (in-room " << p.name << ") " << p.room << ")";
  for (std::size_t i = 0; i < w.objects.size(); ++i) {
    const Object& ob = w.objects[i];
    const ObjectState& s = state.objects()[i];
    if (!known(ob.type)) continue;
    o << "\n    (= (position " << ob.name << ") " << s.on << ")";
    if (!s.content.empty()) o << " (= (content " << ob.name << ") " << s.content << ")";
    if (!ob.color.empty()) o << " (= (color " << ob.name << ") " << ob.color << ")";
    if (!ob.shape.empty()) o << " (= (shape " << ob.name << ") " << ob.shape << ")";
  }
  o << ")\n  (:goal "
    << (goal.empty() ? "(= (in-room " + w.robot.name + ") " +
                           (robot_room ? robot_room->name : w.robot.room) + ")"
                     : goal)
    << ")\n  (:metric minimize (total-cost)))\n";
  return o.str();
}

}  // namespace mobimo::world
