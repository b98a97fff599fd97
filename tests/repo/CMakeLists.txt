# Repository rules checked by CTest: the include layering (tools/check_includes.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME repo_include_rule
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_includes.py ${CMAKE_SOURCE_DIR})
  add_test(NAME repo_include_rule_self_test
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_includes.py --self-test)
  set_tests_properties(repo_include_rule repo_include_rule_self_test PROPERTIES LABELS repo)
endif()
