# One GoogleTest executable per test_*.cpp file; the path validator of `plan` is the
# independent dense check of PTRM paths.
mobimo_add_module_tests(manip LIBS mobimo::manip mobimo::plan)
