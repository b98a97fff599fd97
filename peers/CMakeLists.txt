# Peers: other libraries' implementations of what mobimo does, for tests and benchmarks.
add_library(mobimo_kdl_peer STATIC kdl_peer.cpp)
target_include_directories(mobimo_kdl_peer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(mobimo_kdl_peer PUBLIC mobimo::core ${KDL_PARSER_LIBRARY}
  ${orocos_kdl_LIBRARIES} PkgConfig::URDFDOM)
mobimo_set_warnings(mobimo_kdl_peer)

# The kinematics benchmark (mobimo bench kinematics) as a library function with a typed result.
add_library(mobimo_kinematics_benchmark STATIC kinematics_benchmark.cpp)
target_link_libraries(mobimo_kinematics_benchmark PUBLIC mobimo_kdl_peer)
if(TARGET mobimo::collision)
  target_link_libraries(mobimo_kinematics_benchmark PRIVATE mobimo::collision)
  target_compile_definitions(mobimo_kinematics_benchmark PRIVATE MOBIMO_HAS_COLLISION=1)
endif()
mobimo_set_warnings(mobimo_kinematics_benchmark)
