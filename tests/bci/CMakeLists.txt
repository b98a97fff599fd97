# One GoogleTest executable per test_*.cpp file (tiny nets, few trials: seconds each).
mobimo_add_module_tests(bci LIBS mobimo::bci)
if(TARGET mobimo)
  add_test(NAME bci_test_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bci_cli.sh $<TARGET_FILE:mobimo>)
  set_tests_properties(bci_test_cli PROPERTIES LABELS bci)
endif()
