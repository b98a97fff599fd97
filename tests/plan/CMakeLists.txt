# One GoogleTest executable per test_*.cpp file.
mobimo_add_module_tests(plan LIBS mobimo::plan)

# `mpirun -n 2 mobimo bench plan` = the single-process benchmark (skipped without mpirun).
find_program(MOBIMO_MPIRUN NAMES mpirun mpiexec)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME plan_mpi_bench_shards
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mpi_bench_shards.py
            $<TARGET_FILE:mobimo> "${MOBIMO_MPIRUN}" ${CMAKE_SOURCE_DIR})
  set_tests_properties(plan_mpi_bench_shards PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
