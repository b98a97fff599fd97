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
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()
