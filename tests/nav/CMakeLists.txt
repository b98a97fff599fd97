mobimo_add_module_tests(nav LIBS mobimo::nav)
