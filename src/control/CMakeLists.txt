mobimo_add_module(control)
target_link_libraries(mobimo_control PUBLIC mobimo::core mobimo::world)
