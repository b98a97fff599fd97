find_package(ompl REQUIRED)
find_package(Boost REQUIRED COMPONENTS serialization filesystem system)
file(GLOB MOBIMO_PLAN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mobimo_plan ${MOBIMO_PLAN_SOURCES})
add_library(mobimo::plan ALIAS mobimo_plan)
set_target_properties(mobimo_plan PROPERTIES EXPORT_NAME plan OUTPUT_NAME mobimo_plan)
target_include_directories(mobimo_plan PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(mobimo_plan SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(mobimo_plan PUBLIC mobimo::scene nlohmann_json::nlohmann_json
  PRIVATE ${OMPL_LIBRARIES} Boost::serialization Boost::filesystem Boost::system)
mobimo_set_warnings(mobimo_plan)
