# mobimo::assist: PDDL parser, grounder, heuristics, search, validator, domestic generator,
# knowledge base (knowledge_base.cpp, SQLite) and its HTTP/WebSocket server (kb_*.cpp).
mobimo_add_module(assist)
target_link_libraries(mobimo_assist PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen)
# The knowledge base persists in SQLite; its server uses cpp-httplib (a compiled library). Both
# stay out of the public headers. In the build tree the imported targets are linked; an installed
# mobimo links the plain libraries, so mobimoConfig.cmake needs no extra find_dependency.
find_package(SQLite3 REQUIRED)
# The WebSocket endpoint (kb_websocket.cpp) is Boost.Beast: header-only, private.
find_package(Boost 1.74 REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
foreach(imported SQLite::SQLite3 PkgConfig::HTTPLIB)
  get_target_property(is_global ${imported} IMPORTED_GLOBAL)
  if(NOT is_global)
    set_target_properties(${imported} PROPERTIES IMPORTED_GLOBAL TRUE)
  endif()
endforeach()
target_link_libraries(mobimo_assist
  PRIVATE $<BUILD_INTERFACE:SQLite::SQLite3> $<BUILD_INTERFACE:PkgConfig::HTTPLIB>
          $<BUILD_INTERFACE:Boost::headers>
          $<BUILD_INTERFACE:Threads::Threads>
  INTERFACE $<INSTALL_INTERFACE:sqlite3> $<INSTALL_INTERFACE:cpp-httplib>
            $<INSTALL_INTERFACE:pthread>)
# The executor's robot skills (robot_skills.cpp) drive the navigation and manipulation skills.
target_link_libraries(mobimo_assist PUBLIC mobimo::nav mobimo::manip)
