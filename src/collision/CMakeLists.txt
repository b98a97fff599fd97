find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
mobimo_add_module(collision)
target_include_directories(mobimo_collision SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mobimo_collision
  PUBLIC mobimo::core fcl ${OCTOMAP_LIBRARIES}
  PRIVATE assimp::assimp PkgConfig::URDFDOM pugixml::pugixml yaml-cpp)
# The sphere kernel is built twice from sphere_kernel.inc: AVX2 only in its own file (chosen at
# run time), and both without fused multiply-add so their verdicts are bit-identical.
set_source_files_properties(sphere_kernel_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
set_source_files_properties(sphere_kernel_scalar.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
