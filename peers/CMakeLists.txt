# Peers: other libraries' implementations of what mobimo does, for tests and benchmarks.
add_library(mobimo_kdl_peer STATIC kdl_peer.cpp)
target_include_directories(mobimo_kdl_peer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(mobimo_kdl_peer PUBLIC mobimo::core ${KDL_PARSER_LIBRARY}
  ${orocos_kdl_LIBRARIES} PkgConfig::URDFDOM)
mobimo_set_warnings(mobimo_kdl_peer)
