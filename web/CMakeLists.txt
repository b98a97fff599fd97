# The browser front end: bundled with esbuild into ${CMAKE_BINARY_DIR}/web, which `mobimo kb serve`
# serves at /. Needs Node.js and web/node_modules (`./mobimo.sh setup` runs `npm ci`).
find_program(MOBIMO_NODE node)
if(NOT MOBIMO_NODE OR NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/esbuild)
  message(STATUS "web: Node.js or web/node_modules missing; the front end is not bundled "
                 "(./mobimo.sh setup installs both)")
  return()
endif()
file(GLOB MOBIMO_WEB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
set(MOBIMO_WEB_OUT ${CMAKE_BINARY_DIR}/web)
add_custom_command(
  OUTPUT ${MOBIMO_WEB_OUT}/web/assistant.js ${MOBIMO_WEB_OUT}/index.html
  COMMAND ${MOBIMO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs --out ${MOBIMO_WEB_OUT}
  DEPENDS ${MOBIMO_WEB_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Bundling the browser front end (esbuild)")
add_custom_target(mobimo_web ALL DEPENDS ${MOBIMO_WEB_OUT}/web/assistant.js)
