# mobimo::assist: PDDL parser, grounder, heuristics, search, validator, domestic generator.
file(GLOB MOBIMO_ASSIST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mobimo_assist ${MOBIMO_ASSIST_SOURCES})
add_library(mobimo::assist ALIAS mobimo_assist)
set_target_properties(mobimo_assist PROPERTIES EXPORT_NAME assist OUTPUT_NAME mobimo_assist)
target_include_directories(mobimo_assist PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mobimo_assist PUBLIC nlohmann_json::nlohmann_json)
mobimo_set_warnings(mobimo_assist)
