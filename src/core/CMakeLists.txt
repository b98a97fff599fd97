file(GLOB MOBIMO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mobimo_core ${MOBIMO_CORE_SOURCES})
add_library(mobimo::core ALIAS mobimo_core)
set_target_properties(mobimo_core PROPERTIES EXPORT_NAME core OUTPUT_NAME mobimo_core)
target_include_directories(mobimo_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mobimo_core PUBLIC Eigen3::Eigen PRIVATE PkgConfig::URDFDOM pugixml::pugixml)
mobimo_set_warnings(mobimo_core)
