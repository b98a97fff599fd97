# One GoogleTest executable per test_*.cpp file.
mobimo_add_module_tests(assist LIBS mobimo::assist)
