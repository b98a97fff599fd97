# One test executable per test_*.cpp file.
file(GLOB MOBIMO_IMITATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(test_source IN LISTS MOBIMO_IMITATION_TESTS)
  get_filename_component(test_name ${test_source} NAME_WE)
  mobimo_add_test(imitation_${test_name} SOURCES ${test_source} LIBS mobimo::imitation)
endforeach()
