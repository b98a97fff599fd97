# Python bindings: the package `mobimo` (build/python/mobimo: __init__.py, the extension
# _mobimo and the .pyi stubs generated from it), its pytest suite run by CTest, and its install
# under the interpreter's site-packages. Needs pybind11-dev; NumPy and pytest at run time.
if(MOBIMO_SANITIZE OR MOBIMO_FUZZ)
  # an instrumented extension cannot be loaded by an uninstrumented interpreter
  message(STATUS "mobimo: Python bindings skipped in sanitizer and fuzz builds")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter (the one python3-numpy and python3-pytest belong to), not a pyenv one
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(python_tests core collision scene_plan world imitation motor reach assist control nav manip
    bci stubs leak examples install)

if(NOT pybind11_FOUND)
  message(STATUS "mobimo: pybind11 not found (Debian: pybind11-dev): Python bindings skipped")
  # the tests still exist and report themselves skipped
  if(MOBIMO_BUILD_TESTS AND Python3_Interpreter_FOUND)
    foreach(name IN LISTS python_tests)
      add_test(NAME python_${name}
        COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_pytest.py --unbuilt
                ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${name}.py)
      set_tests_properties(python_${name} PROPERTIES LABELS python SKIP_RETURN_CODE 77)
    endforeach()
  endif()
  return()
endif()

set(package_dir ${CMAKE_BINARY_DIR}/python/mobimo)
# one translation unit per library module keeps a rebuild after a header change short
pybind11_add_module(_mobimo MODULE
  src/module.cpp src/core.cpp src/collision.cpp src/scene.cpp src/plan.cpp src/imitation.cpp
  src/motor.cpp src/reach.cpp src/assist.cpp src/world.cpp src/control.cpp src/nav.cpp
  src/manip.cpp)
target_link_libraries(_mobimo PRIVATE mobimo::core mobimo::collision mobimo::scene
  mobimo::plan mobimo::imitation mobimo::motor mobimo::reach mobimo::assist mobimo::world
  mobimo::control mobimo::nav mobimo::manip)
mobimo_set_warnings(_mobimo)
# -O2 as the library (pybind11 asks for -Os), symbols hidden (pybind11's default)
target_compile_options(_mobimo PRIVATE -O2)
set_target_properties(_mobimo PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# the BCI apart: its library links libtorch (~0.9 s to load), mobimo.bci imports it on first use
pybind11_add_module(_mobimo_bci MODULE src/bci_module.cpp src/bci.cpp)
target_link_libraries(_mobimo_bci PRIVATE mobimo::core mobimo::bci)
mobimo_set_warnings(_mobimo_bci)
target_compile_options(_mobimo_bci PRIVATE -O2)
set_target_properties(_mobimo_bci PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
configure_file(mobimo/bci.py ${package_dir}/bci.py COPYONLY)
# the stubs of _mobimo (below) import both extensions
add_dependencies(_mobimo _mobimo_bci)

set(MOBIMO_VERSION ${PROJECT_VERSION})
configure_file(mobimo/__init__.py ${package_dir}/__init__.py @ONLY)
set(stub_modules core collision scene world plan imitation motor reach assist control nav manip bci)
set(stubs "")
foreach(name IN LISTS stub_modules)
  list(APPEND stubs ${package_dir}/${name}.pyi)
endforeach()
# the stubs are generated from the built module's signatures and docstrings
add_custom_command(TARGET _mobimo POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
          ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py ${package_dir}
  COMMENT "mobimo: Python stubs (.pyi)" VERBATIM)
# a rebuild of the BCI extension alone regenerates them too (skipped before _mobimo exists)
add_custom_command(TARGET _mobimo_bci POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
          ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py --if-built
          ${package_dir}
  COMMENT "mobimo: Python stubs (.pyi)" VERBATIM)

# install: the package under the interpreter's site-packages (relative to the prefix)
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c [=[
import os, sys, sysconfig
prefix = os.path.normpath(sys.argv[1])
own = sysconfig.get_path("platlib")
if own.startswith(prefix + os.sep):
    print(os.path.relpath(own, prefix))
else:
    print(os.path.relpath(sysconfig.get_path("platlib", "posix_prefix",
          vars={"platbase": prefix, "base": prefix}), prefix))
]=] ${CMAKE_INSTALL_PREFIX}
  OUTPUT_VARIABLE python_site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(MOBIMO_PYTHON_INSTALL_DIR "${python_site}" CACHE STRING
  "where `cmake --install` puts the mobimo package, relative to the prefix")
install(TARGETS _mobimo _mobimo_bci LIBRARY DESTINATION ${MOBIMO_PYTHON_INSTALL_DIR}/mobimo COMPONENT python)
install(FILES ${package_dir}/__init__.py ${package_dir}/bci.py ${stubs}
  DESTINATION ${MOBIMO_PYTHON_INSTALL_DIR}/mobimo COMPONENT python)

if(MOBIMO_BUILD_TESTS)
  foreach(name IN LISTS python_tests)
    add_test(NAME python_${name}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_pytest.py
              ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${name}.py
      WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(python_${name} PROPERTIES LABELS python SKIP_RETURN_CODE 77
      ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${CMAKE_BINARY_DIR}/python;MOBIMO_SHARED_DIR=${MOBIMO_SHARED_DIR};MOBIMO_CLI=$<TARGET_FILE:mobimo>;MOBIMO_BUILD_DIR=${CMAKE_BINARY_DIR};MOBIMO_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endforeach()
  set_tests_properties(python_install PROPERTIES RUN_SERIAL TRUE)
endif()
