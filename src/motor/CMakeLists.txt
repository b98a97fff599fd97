# motor: 19-DOF upper-body model, weighted DLS tracking, joint-weight learning, group statistics.
find_package(Boost REQUIRED)
file(GLOB MOBIMO_MOTOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT TARGET mobimo::imitation)
  # the MVNX input adapter needs the shared reader of the imitation module
  list(FILTER MOBIMO_MOTOR_SOURCES EXCLUDE REGEX "recording_io\\.cpp$")
endif()
add_library(mobimo_motor ${MOBIMO_MOTOR_SOURCES})
add_library(mobimo::motor ALIAS mobimo_motor)
set_target_properties(mobimo_motor PROPERTIES EXPORT_NAME motor OUTPUT_NAME mobimo_motor)
target_include_directories(mobimo_motor PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mobimo_motor PUBLIC mobimo::core PRIVATE Boost::headers)
if(TARGET mobimo::imitation)
  target_link_libraries(mobimo_motor PUBLIC mobimo::imitation)
  target_compile_definitions(mobimo_motor PUBLIC MOBIMO_MOTOR_HAS_MVNX_READER=1)
endif()
mobimo_set_warnings(mobimo_motor)
