# One GoogleTest executable per test_*.cpp file.
mobimo_add_module_tests(collision LIBS mobimo::collision mobimo_kdl_peer)
