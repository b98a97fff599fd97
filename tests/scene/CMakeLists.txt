# One GoogleTest executable per test_*.cpp file.
mobimo_add_module_tests(scene LIBS mobimo::scene)
