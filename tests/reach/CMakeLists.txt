# One GoogleTest executable per test_*.cpp file (pugixml: the SVG pictures are parsed as XML).
mobimo_add_module_tests(reach LIBS mobimo::reach pugixml::pugixml mobimo_kdl_peer)

# `mpirun -n 2 mobimo reach build` gives the single-process map (skipped without mpirun).
if(TARGET mobimo)
  add_test(NAME reach_mpi_build
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_build.sh $<TARGET_FILE:mobimo> ${CMAKE_SOURCE_DIR})
  set_tests_properties(reach_mpi_build PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
