# Command-line contract tests: JSON output, exit codes, messages; and the installed package.
add_test(NAME cli_contract
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:mobimo> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_install_and_find_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_install_and_find_package PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
