# One test executable per test_*.cpp file.
file(GLOB MOBIMO_IMITATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)

# The physics replay test links MuJoCo (libmujoco-dev); not built when MuJoCo is absent.
find_library(MUJOCO_LIBRARY mujoco)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
set(MOBIMO_PHYSICS_REPLAY_TEST ${CMAKE_CURRENT_SOURCE_DIR}/test_physics_replay.cpp)
if(NOT (MUJOCO_LIBRARY AND MUJOCO_INCLUDE_DIR))
  message(STATUS "MuJoCo not found: imitation_test_physics_replay is not built")
  list(REMOVE_ITEM MOBIMO_IMITATION_TESTS ${MOBIMO_PHYSICS_REPLAY_TEST})
endif()

foreach(test_source IN LISTS MOBIMO_IMITATION_TESTS)
  get_filename_component(test_name ${test_source} NAME_WE)
  mobimo_add_test(imitation_${test_name} SOURCES ${test_source} LIBS mobimo::imitation)
endforeach()

if(TARGET imitation_test_physics_replay)
  target_include_directories(imitation_test_physics_replay SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(imitation_test_physics_replay PRIVATE ${MUJOCO_LIBRARY})
endif()
