# Checks over the repository itself (not over one module).
add_test(NAME repo_self_contained
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_self_contained.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(repo_self_contained PROPERTIES LABELS repo TIMEOUT 60)
