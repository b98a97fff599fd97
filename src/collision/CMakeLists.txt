find_package(assimp REQUIRED)
file(GLOB MOBIMO_COLLISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mobimo_collision ${MOBIMO_COLLISION_SOURCES})
add_library(mobimo::collision ALIAS mobimo_collision)
set_target_properties(mobimo_collision PROPERTIES EXPORT_NAME collision OUTPUT_NAME mobimo_collision)
target_include_directories(mobimo_collision PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(mobimo_collision SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mobimo_collision
  PUBLIC mobimo::core fcl ${OCTOMAP_LIBRARIES}
  PRIVATE assimp::assimp PkgConfig::URDFDOM pugixml::pugixml)
mobimo_set_warnings(mobimo_collision)
