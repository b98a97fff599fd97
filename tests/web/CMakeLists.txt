# The browser front end in a real browser: Debian's Chromium driven by playwright-core.
# Skipped (CTest SKIPPED, exit 77) when Node.js, web/node_modules or Chromium is missing.
find_program(MOBIMO_NODE node)
if(NOT MOBIMO_NODE)
  set(MOBIMO_NODE node)
endif()
add_test(NAME web_assistant_screen
  COMMAND ${MOBIMO_NODE} ${CMAKE_SOURCE_DIR}/web/tests/assistant.test.mjs
          --mobimo $<TARGET_FILE:mobimo> --web ${CMAKE_BINARY_DIR}/web
          --artifacts ${CMAKE_BINARY_DIR}/web-artifacts
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(web_assistant_screen PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME web_viewers
  COMMAND ${MOBIMO_NODE} ${CMAKE_SOURCE_DIR}/web/tests/viewer.test.mjs
          --mobimo $<TARGET_FILE:mobimo> --web ${CMAKE_BINARY_DIR}/web
          --artifacts ${CMAKE_BINARY_DIR}/web-artifacts
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(web_viewers PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT 300
  ENVIRONMENT "MOBIMO_SHARED_DIR=${MOBIMO_SHARED_DIR}")
add_test(NAME web_reconnect
  COMMAND ${MOBIMO_NODE} ${CMAKE_SOURCE_DIR}/web/tests/reconnect.test.mjs
          --mobimo $<TARGET_FILE:mobimo> --web ${CMAKE_BINARY_DIR}/web
          --artifacts ${CMAKE_BINARY_DIR}/web-artifacts
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(web_reconnect PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME web_map_viewer
  COMMAND ${MOBIMO_NODE} ${CMAKE_SOURCE_DIR}/web/tests/map-viewer.test.mjs
          --mobimo $<TARGET_FILE:mobimo> --web ${CMAKE_BINARY_DIR}/web
          --artifacts ${CMAKE_BINARY_DIR}/web-artifacts
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(web_map_viewer PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT 300)
