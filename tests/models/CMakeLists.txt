# Tests of models/*.urdf and *.srdf, one executable per test_*.cpp file.
#
# test_core_*.cpp read the models through mobimo's core library. Every other test checks the
# files against the design facts with independent tools only (urdfdom, kdl_parser/KDL, FCL,
# pugixml), so it neither links nor waits for mobimo::core (mobimo_kdl_peer links core too).
add_library(mobimo_models_test_deps INTERFACE)
target_include_directories(mobimo_models_test_deps SYSTEM INTERFACE
  ${KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(mobimo_models_test_deps INTERFACE ${KDL_PARSER_LIBRARY}
  ${orocos_kdl_LIBRARIES} PkgConfig::URDFDOM Eigen3::Eigen fcl pugixml::pugixml)

file(GLOB MOBIMO_MODELS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(test_source IN LISTS MOBIMO_MODELS_TESTS)
  get_filename_component(test_name ${test_source} NAME_WE)
  if(test_name MATCHES "^test_core_")
    mobimo_add_test(models_${test_name} SOURCES ${test_source}
      LIBS mobimo::core mobimo_kdl_peer mobimo_models_test_deps)
  else()
    mobimo_add_test(models_${test_name} SOURCES ${test_source} LIBS mobimo_models_test_deps)
  endif()
endforeach()
