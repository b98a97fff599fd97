# motor: 19-DOF upper-body model, weighted DLS tracking, joint-weight learning, group statistics.
# MVNX input and output share the imitation module's reader and segment tables.
find_package(Boost REQUIRED)
mobimo_add_module(motor)
target_link_libraries(mobimo_motor PUBLIC mobimo::core mobimo::imitation nlohmann_json::nlohmann_json
  PRIVATE Boost::headers)
target_compile_definitions(mobimo_motor PUBLIC MOBIMO_MOTOR_HAS_MVNX_READER=1)
