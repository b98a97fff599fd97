mobimo_add_module_tests(world LIBS mobimo::world)
