# One GoogleTest executable per test_*.cpp file.
mobimo_add_module_tests(core LIBS mobimo::core mobimo_kdl_peer)
