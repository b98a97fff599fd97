# One GoogleTest executable per test_*.cpp file; the path validator of `plan` is the
# independent dense check of PTRM paths.
mobimo_add_module_tests(manip LIBS mobimo::manip mobimo::plan)

# The CLI contract of `ptrm` and `manip` (JSON, exit 2 with one line, a grasp that succeeds).
add_test(NAME manip_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_manip.sh
  $<TARGET_FILE:mobimo> ${CMAKE_SOURCE_DIR})
set_tests_properties(manip_cli PROPERTIES LABELS manip TIMEOUT 300)
