mobimo_add_module_tests(control LIBS mobimo::control)
