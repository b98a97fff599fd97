# One GoogleTest executable per test_*.cpp file.
# The physics replay test links MuJoCo (libmujoco-dev); not built when MuJoCo is absent.
find_library(MUJOCO_LIBRARY mujoco)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
set(MOBIMO_IMITATION_SKIPPED_TESTS "")
if(NOT (MUJOCO_LIBRARY AND MUJOCO_INCLUDE_DIR))
  message(STATUS "MuJoCo not found: imitation_test_physics_replay is not built")
  set(MOBIMO_IMITATION_SKIPPED_TESTS test_physics_replay)
endif()
mobimo_add_module_tests(imitation LIBS mobimo::imitation mobimo_kdl_peer EXCLUDE ${MOBIMO_IMITATION_SKIPPED_TESTS})

if(TARGET imitation_test_physics_replay)
  target_include_directories(imitation_test_physics_replay SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(imitation_test_physics_replay PRIVATE ${MUJOCO_LIBRARY})
endif()

# The CLI of the imitation commands (mocap info, imitate --naoqi/--replay, replay).
add_test(NAME imitation_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_imitation_cli.sh $<TARGET_FILE:mobimo> ${CMAKE_SOURCE_DIR})
set_tests_properties(imitation_cli PROPERTIES LABELS imitation
  ENVIRONMENT "MOBIMO_SHARED_DIR=${MOBIMO_SHARED_DIR}")
