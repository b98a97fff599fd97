# One GoogleTest executable per test_*.cpp file (tiny nets, few trials: seconds each).
mobimo_add_module_tests(bci LIBS mobimo::bci)
