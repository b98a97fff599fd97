# Checks over the repository itself (not over one module): it explains itself (no pointer at
# files outside it), and the include layering of docs/architecture.md (tools/check_includes.py).
add_test(NAME repo_self_contained
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_self_contained.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(repo_self_contained PROPERTIES LABELS repo TIMEOUT 60)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME repo_include_rule
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_includes.py ${CMAKE_SOURCE_DIR})
  add_test(NAME repo_include_rule_self_test
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_includes.py --self-test)
  set_tests_properties(repo_include_rule repo_include_rule_self_test PROPERTIES LABELS repo)
endif()
# The CLI stays thin: no apps/mobimo/*_command.cpp over 250 lines (allow-list in the script for
# the files still being thinned on other branches; empty it as they merge).
add_test(NAME repo_command_length
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_command_length.sh ${CMAKE_SOURCE_DIR})
add_test(NAME repo_command_length_self_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_command_length.sh --self-test)
set_tests_properties(repo_command_length repo_command_length_self_test PROPERTIES LABELS repo
  WILL_FAIL OFF)
