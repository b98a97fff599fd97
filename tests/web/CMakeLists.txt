# The browser front end in a real browser: Debian's Chromium driven by playwright-core.
# Skipped (CTest SKIPPED, exit 77) when Node.js, web/node_modules or Chromium is missing.
find_program(MOBIMO_NODE node)
if(NOT MOBIMO_NODE)
  set(MOBIMO_NODE node)
endif()
# test name, script in web/tests/, timeout [s]
foreach(test IN ITEMS "web_assistant_screen assistant 600" "web_viewers viewer 300"
                      "web_reconnect reconnect 300" "web_map_viewer map-viewer 300")
  string(REPLACE " " ";" fields ${test})
  list(GET fields 0 name)
  list(GET fields 1 script)
  list(GET fields 2 timeout)
  add_test(NAME ${name}
    COMMAND ${MOBIMO_NODE} ${CMAKE_SOURCE_DIR}/web/tests/${script}.test.mjs
            --mobimo $<TARGET_FILE:mobimo> --web ${CMAKE_BINARY_DIR}/web
            --artifacts ${CMAKE_BINARY_DIR}/web-artifacts
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT ${timeout}
    ENVIRONMENT "MOBIMO_SHARED_DIR=${MOBIMO_SHARED_DIR}")
endforeach()
