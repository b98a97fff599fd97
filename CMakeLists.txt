cmake_minimum_required(VERSION 3.22)
project(mobimo VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(MOBIMO_WERROR "Treat warnings as errors" ON)
option(MOBIMO_BUILD_TESTS "Build the tests" ON)
option(MOBIMO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOBIMO_FUZZ "Build the libFuzzer targets of fuzz/ (clang; sanitizers on)" OFF)

# Release speed with assertions kept on (internal invariants stay checked).
set(CMAKE_CXX_FLAGS_RELWITHASSERT "-O2" CACHE STRING "" FORCE)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithAssert)
endif()

# Sanitized builds (./mobimo.sh test with MOBIMO_SANITIZE=1, ./mobimo.sh fuzz) live in build
# folders of their own: every object, tests included, is instrumented, and a UB report fails.
if(MOBIMO_SANITIZE OR MOBIMO_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MOBIMO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MOBIMO_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(MobimoHelpers)
include(MobimoDependencies)
include(GNUInstallDirs)

# Where tests find the shared recordings (skipped cleanly when absent).
get_filename_component(MOBIMO_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)

# Modules, lowest first; each folder owns its CMakeLists.txt.
set(MOBIMO_MODULES core collision scene world imitation motor reach plan control nav manip assist bci)
foreach(module IN LISTS MOBIMO_MODULES)
  if(EXISTS ${CMAKE_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()

add_subdirectory(peers)
add_subdirectory(apps/mobimo)
option(MOBIMO_BUILD_BENCH "Build the Google Benchmark micro-benchmarks of bench/" ON)
if(MOBIMO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MOBIMO_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(web)

# Which modules' tests are built (default all; the sanitized CI build takes a subset, see
# mobimo.sh). The models, CLI and example tests are always built.
set(MOBIMO_TEST_MODULES "${MOBIMO_MODULES}" CACHE STRING "modules whose tests are built")
if(MOBIMO_BUILD_TESTS)
  enable_testing()
  foreach(module IN LISTS MOBIMO_MODULES)
    if(module IN_LIST MOBIMO_TEST_MODULES AND EXISTS ${CMAKE_SOURCE_DIR}/tests/${module}/CMakeLists.txt)
      add_subdirectory(tests/${module})
    endif()
  endforeach()
  foreach(extra models cli repo web)
    if(EXISTS ${CMAKE_SOURCE_DIR}/tests/${extra}/CMakeLists.txt)
      add_subdirectory(tests/${extra})
    endif()
  endforeach()
  add_subdirectory(docs/examples)
  # The GoogleTest executables that do not start the CLI: what the sanitized build builds
  # (mobimo.sh), so that it compiles neither the CLI nor the modules no test of it needs.
  get_property(mobimo_test_targets GLOBAL PROPERTY MOBIMO_TEST_TARGETS)
  set(mobimo_library_test_targets)
  foreach(test_target IN LISTS mobimo_test_targets)
    get_target_property(test_deps ${test_target} MANUALLY_ADDED_DEPENDENCIES)
    if(NOT "mobimo" IN_LIST test_deps)
      list(APPEND mobimo_library_test_targets ${test_target})
    endif()
  endforeach()
  add_custom_target(mobimo_library_tests DEPENDS ${mobimo_library_test_targets})
endif()

# Python bindings (python/, docs/python.md): built when pybind11 is found, else a message
option(MOBIMO_PYTHON "Build the Python package mobimo (needs pybind11-dev)" ON)
if(MOBIMO_PYTHON)
  add_subdirectory(python)
endif()

include(MobimoInstall)
