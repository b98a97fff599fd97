#pragma once
// The knowledge-base symbols of a world: its objects, furniture, persons and rooms as a PDDL
// problem of the domestic domain (scenes/assist/domestic.pddl), so that one world file seeds both
// the simulation and the knowledge base (`mobimo kb serve --world FILE`).
#include <mobimo/world/world_state.hpp>

#include <functional>
#include <string>

namespace mobimo::world {

/// A PDDL problem `problem_name` for `domain`: every furniture piece, person-held and placed
/// object typed by its `type`, and the initial state: (connected a b) both ways for every door,
/// (= (in-room x) room) for furniture, persons and the robot (room by position), (arm-empty r)
/// unless the state holds an object, (= (position o) holder), (= (content|color|shape o) v).
/// The goal is `goal` (a PDDL goal expression, default the robot staying where it is).
/// Rooms, persons, drinks, colours and shapes are the domain's constants and are not declared.
/// `known_type`: furniture and objects whose type the domain does not have (a couch, a seat) are
/// left out, with their facts; empty: everything is exported.
std::string pddlProblem(const WorldState& state, const std::string& problem_name,
                        const std::string& domain = "domestic", const std::string& goal = "",
                        const std::function<bool(const std::string&)>& known_type = {});

}  // namespace mobimo::world
