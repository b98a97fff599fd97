find_package(assimp REQUIRED)
mobimo_add_module(collision)
target_include_directories(mobimo_collision SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mobimo_collision
  PUBLIC mobimo::core fcl ${OCTOMAP_LIBRARIES}
  PRIVATE assimp::assimp PkgConfig::URDFDOM pugixml::pugixml)
