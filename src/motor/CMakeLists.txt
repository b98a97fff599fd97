# motor: 19-DOF upper-body model, weighted DLS tracking, joint-weight learning, group statistics.
find_package(Boost REQUIRED)
if(TARGET mobimo::imitation)
  mobimo_add_module(motor)
else()
  # the MVNX input adapter needs the shared reader of the imitation module
  mobimo_add_module(motor EXCLUDE_REGEX "recording_io\\.cpp$")
endif()
target_link_libraries(mobimo_motor PUBLIC mobimo::core PRIVATE Boost::headers)
if(TARGET mobimo::imitation)
  target_link_libraries(mobimo_motor PUBLIC mobimo::imitation)
  target_compile_definitions(mobimo_motor PUBLIC MOBIMO_MOTOR_HAS_MVNX_READER=1)
endif()
