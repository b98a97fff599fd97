# The CLI: one file per command group, thin over the library.
file(GLOB MOBIMO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mobimo ${MOBIMO_CLI_SOURCES})
target_link_libraries(mobimo PRIVATE mobimo::core nlohmann_json::nlohmann_json CLI11::CLI11
  mobimo_kdl_peer mobimo_kinematics_benchmark)
# MPI shards map builds and planner benchmarks when started by mpirun (apps/mobimo/mpi_session.hpp).
find_package(MPI REQUIRED COMPONENTS C)
target_link_libraries(mobimo PRIVATE MPI::MPI_C)
foreach(module IN LISTS MOBIMO_MODULES)
  if(module STREQUAL "core")
    continue()
  endif()
  if(TARGET mobimo::${module})
    target_link_libraries(mobimo PRIVATE mobimo::${module})
    string(TOUPPER ${module} module_upper)
    target_compile_definitions(mobimo PRIVATE MOBIMO_HAS_${module_upper}=1)
  endif()
endforeach()
# Command groups whose file is present (a module may grow commands over time).
foreach(group imitate motor plan bench_plan bench_imitation kb world nav manip bci executor view)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${group}_command.cpp)
    string(TOUPPER ${group} group_upper)
    target_compile_definitions(mobimo PRIVATE MOBIMO_HAS_${group_upper}_COMMAND=1)
  endif()
endforeach()
# `mobimo view` serves its page with cpp-httplib (as the knowledge base server does).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MOBIMO_CLI_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(mobimo PRIVATE PkgConfig::MOBIMO_CLI_HTTPLIB)
# The bundled browser front end (web/, built by the `web` target) that `kb serve` serves at /.
target_compile_definitions(mobimo PRIVATE MOBIMO_WEB_DIR="${CMAKE_BINARY_DIR}/web")
mobimo_set_warnings(mobimo)
install(TARGETS mobimo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
