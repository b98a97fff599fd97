# One GoogleTest executable per test_*.cpp file.
mobimo_add_module_tests(assist LIBS mobimo::assist)
# Knowledge base tests read SQLite directly and talk HTTP with cpp-httplib; the restart test
# starts the built CLI (`mobimo kb serve`) as a child process.
foreach(kb_test assist_test_knowledge_base assist_test_kb_server assist_test_kb_restart
                assist_test_menu_service assist_test_executor_service
                assist_test_kb_hardening)
  if(TARGET ${kb_test})
    target_link_libraries(${kb_test} PRIVATE SQLite::SQLite3 PkgConfig::HTTPLIB)
  endif()
endforeach()
if(TARGET assist_test_kb_restart AND TARGET mobimo)
  target_compile_definitions(assist_test_kb_restart PRIVATE
    MOBIMO_CLI_PATH="$<TARGET_FILE:mobimo>")
  add_dependencies(assist_test_kb_restart mobimo)
endif()
add_test(NAME assist_test_kb_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_kb_cli.sh $<TARGET_FILE:mobimo> ${CMAKE_SOURCE_DIR})
set_tests_properties(assist_test_kb_cli PROPERTIES SKIP_RETURN_CODE 77)  # without curl

# The WebSocket endpoint against an independent client (Debian python3-websockets; skipped, 77,
# when the library is missing).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND TARGET mobimo)
  add_test(NAME assist_test_ws_interop
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_ws_interop.py
            $<TARGET_FILE:mobimo> ${CMAKE_SOURCE_DIR})
  set_tests_properties(assist_test_ws_interop PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
    LABELS assist)
endif()
