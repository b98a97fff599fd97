mobimo_add_module_tests(nav LIBS mobimo::nav)
# The CLI contract of `world` and `nav` (JSON fields, exit codes, one-line messages).
if(TARGET mobimo)
  add_test(NAME nav_cli_contract
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_nav_cli.sh $<TARGET_FILE:mobimo> ${CMAKE_SOURCE_DIR})
  set_tests_properties(nav_cli_contract PROPERTIES LABELS nav)
endif()
