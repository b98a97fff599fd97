# libFuzzer targets, one per reader (fuzz/README.md). Configured only with -DMOBIMO_FUZZ=ON and
# clang, in a build folder of their own (./mobimo.sh fuzz): the whole library is then compiled
# with coverage instrumentation, AddressSanitizer and UndefinedBehaviorSanitizer.
set(MOBIMO_FUZZ_TARGETS)
function(mobimo_add_fuzzer name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_compile_definitions(fuzz_${name} PRIVATE MOBIMO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  mobimo_set_warnings(fuzz_${name})
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(MOBIMO_FUZZ_TARGETS ${MOBIMO_FUZZ_TARGETS} fuzz_${name} PARENT_SCOPE)
endfunction()

mobimo_add_fuzzer(urdf mobimo::core mobimo::collision)
mobimo_add_fuzzer(srdf mobimo::core)
mobimo_add_fuzzer(mvnx mobimo::imitation)
mobimo_add_fuzzer(bvh mobimo::imitation)
mobimo_add_fuzzer(mocap_yaml mobimo::imitation)
mobimo_add_fuzzer(mxtp mobimo::imitation)
mobimo_add_fuzzer(scene mobimo::scene)
# The PDDL parser alone (pddl_parser.cpp): mobimo::assist would bring the planners, the maps and
# the knowledge-base server into the instrumented build for nothing the parser uses.
foreach(pddl IN ITEMS pddl_domain pddl_problem)
  mobimo_add_fuzzer(${pddl} Eigen3::Eigen)
  target_sources(fuzz_${pddl} PRIVATE ${CMAKE_SOURCE_DIR}/src/assist/pddl_parser.cpp)
  target_include_directories(fuzz_${pddl} PRIVATE ${CMAKE_SOURCE_DIR}/include)
endforeach()
mobimo_add_fuzzer(reach_map mobimo::reach)
mobimo_add_fuzzer(world mobimo::world)
# The EEG readers alone (signal.cpp, gdf.cpp, preprocess.cpp for resampling): mobimo::bci would
# bring libtorch into an instrumented build for nothing the readers use.
mobimo_add_fuzzer(edf Eigen3::Eigen ${EDFLIB_LIBRARY} ${BIOSIG_LIBRARY})
target_sources(fuzz_edf PRIVATE ${CMAKE_SOURCE_DIR}/src/bci/signal.cpp
                                ${CMAKE_SOURCE_DIR}/src/bci/gdf.cpp
                                ${CMAKE_SOURCE_DIR}/src/bci/preprocess.cpp)
target_include_directories(fuzz_edf PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src/bci)
target_include_directories(fuzz_edf SYSTEM PRIVATE ${EDFLIB_INCLUDE_DIR})

add_custom_target(fuzzers DEPENDS ${MOBIMO_FUZZ_TARGETS})
