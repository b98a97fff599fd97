# mobimo_set_warnings(target): the project's warning set; errors when MOBIMO_WERROR is on.
function(mobimo_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wcast-align -Woverloaded-virtual)
  if(MOBIMO_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# mobimo_add_test(name SOURCES ... LIBS ...): a GoogleTest executable registered with CTest.
function(mobimo_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MOBIMO_SOURCE_DIR="${CMAKE_SOURCE_DIR}" MOBIMO_SHARED_DIR="${MOBIMO_SHARED_DIR}")
  mobimo_set_warnings(${name})
  # label = the module (executables are named <module>_test_<what>): `ctest -L imitation`
  string(REGEX REPLACE "_test_.*$" "" module ${name})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${module})
  set_property(GLOBAL APPEND PROPERTY MOBIMO_TEST_TARGETS ${name})  # mobimo_library_tests
endfunction()

# mobimo_add_module(NAME [EXTRA_SOURCES ...] [EXCLUDE_REGEX re]): library mobimo_<NAME> from
# src/<NAME>/*.cpp, alias mobimo::<NAME> (exported as such), public headers in include/.
function(mobimo_add_module name)
  cmake_parse_arguments(M "" "EXCLUDE_REGEX" "EXTRA_SOURCES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(M_EXCLUDE_REGEX)
    list(FILTER sources EXCLUDE REGEX "${M_EXCLUDE_REGEX}")
  endif()
  add_library(mobimo_${name} ${sources} ${M_EXTRA_SOURCES})
  add_library(mobimo::${name} ALIAS mobimo_${name})
  set_target_properties(mobimo_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME mobimo_${name})
  target_include_directories(mobimo_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  mobimo_set_warnings(mobimo_${name})
endfunction()

# mobimo_add_module_tests(MODULE LIBS ...): one GoogleTest executable <MODULE>_<file> per
# tests/<MODULE>/test_*.cpp, minus the files in EXCLUDE.
function(mobimo_add_module_tests module)
  cmake_parse_arguments(T "" "" "LIBS;EXCLUDE" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  foreach(test_source IN LISTS tests)
    get_filename_component(test_name ${test_source} NAME_WE)
    if(test_name IN_LIST T_EXCLUDE)
      continue()
    endif()
    mobimo_add_test(${module}_${test_name} SOURCES ${test_source} LIBS ${T_LIBS})
  endforeach()
endfunction()
