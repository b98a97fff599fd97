find_package(yaml-cpp REQUIRED)
mobimo_add_module(world)
target_link_libraries(mobimo_world PUBLIC mobimo::core mobimo::collision PRIVATE yaml-cpp)
