find_package(yaml-cpp REQUIRED)
file(GLOB MOBIMO_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mobimo_scene ${MOBIMO_SCENE_SOURCES})
add_library(mobimo::scene ALIAS mobimo_scene)
set_target_properties(mobimo_scene PROPERTIES EXPORT_NAME scene OUTPUT_NAME mobimo_scene)
target_include_directories(mobimo_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mobimo_scene PUBLIC mobimo::core mobimo::collision PRIVATE yaml-cpp)
mobimo_set_warnings(mobimo_scene)
