# The CLI: one file per command group, thin over the library.
file(GLOB MOBIMO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mobimo ${MOBIMO_CLI_SOURCES})
target_link_libraries(mobimo PRIVATE mobimo::core nlohmann_json::nlohmann_json CLI11::CLI11
  mobimo_kdl_peer)
foreach(module collision assist)
  if(TARGET mobimo::${module})
    target_link_libraries(mobimo PRIVATE mobimo::${module})
    string(TOUPPER ${module} module_upper)
    target_compile_definitions(mobimo PRIVATE MOBIMO_HAS_${module_upper}=1)
  endif()
endforeach()
mobimo_set_warnings(mobimo)
install(TARGETS mobimo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
