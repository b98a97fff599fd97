find_package(ompl REQUIRED)
find_package(Boost REQUIRED COMPONENTS serialization filesystem system)
mobimo_add_module(plan)
target_include_directories(mobimo_plan SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(mobimo_plan PUBLIC mobimo::scene nlohmann_json::nlohmann_json
  PRIVATE ${OMPL_LIBRARIES} Boost::serialization Boost::filesystem Boost::system)
