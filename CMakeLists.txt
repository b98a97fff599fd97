cmake_minimum_required(VERSION 3.22)
project(mobimo VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(MOBIMO_WERROR "Treat warnings as errors" ON)
option(MOBIMO_BUILD_TESTS "Build the tests" ON)

# Release speed with assertions kept on (internal invariants stay checked).
set(CMAKE_CXX_FLAGS_RELWITHASSERT "-O2" CACHE STRING "" FORCE)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithAssert)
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
add_subdirectory(bench)

if(MOBIMO_BUILD_TESTS)
  enable_testing()
  foreach(module IN LISTS MOBIMO_MODULES)
    if(EXISTS ${CMAKE_SOURCE_DIR}/tests/${module}/CMakeLists.txt)
      add_subdirectory(tests/${module})
    endif()
  endforeach()
  foreach(extra models cli repo)
    if(EXISTS ${CMAKE_SOURCE_DIR}/tests/${extra}/CMakeLists.txt)
      add_subdirectory(tests/${extra})
    endif()
  endforeach()
  add_subdirectory(docs/examples)
endif()

include(MobimoInstall)
