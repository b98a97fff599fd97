# One test executable per test_*.cpp file.
file(GLOB MOBIMO_MOTOR_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(test_source IN LISTS MOBIMO_MOTOR_TESTS)
  get_filename_component(test_name ${test_source} NAME_WE)
  mobimo_add_test(motor_${test_name} SOURCES ${test_source} LIBS mobimo::motor)
endforeach()
