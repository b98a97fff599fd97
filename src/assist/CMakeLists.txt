# mobimo::assist: PDDL parser, grounder, heuristics, search, validator, domestic generator.
mobimo_add_module(assist)
target_link_libraries(mobimo_assist PUBLIC nlohmann_json::nlohmann_json)
