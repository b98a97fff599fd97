mobimo_add_module(nav)
target_link_libraries(mobimo_nav PUBLIC mobimo::world mobimo::control mobimo::plan mobimo::reach)
