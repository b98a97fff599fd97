# Benchmarks live in the CLI (`mobimo bench ...`) so that users run them on their machines;
# this folder holds Google Benchmark micro-benchmarks.
file(GLOB MOBIMO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(MOBIMO_BENCH_SOURCES)
  find_package(benchmark REQUIRED)
  foreach(source IN LISTS MOBIMO_BENCH_SOURCES)
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE mobimo::core benchmark::benchmark mobimo_kdl_peer)
    mobimo_set_warnings(${name})
  endforeach()
endif()
