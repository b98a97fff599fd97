find_package(yaml-cpp REQUIRED)
mobimo_add_module(scene)
target_link_libraries(mobimo_scene PUBLIC mobimo::core mobimo::collision PRIVATE yaml-cpp)
