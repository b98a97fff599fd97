find_package(TBB REQUIRED)
# FindHDF5 needs the C language enabled; Debian's hdf5.pc gives the serial C library directly.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
file(GLOB MOBIMO_REACH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mobimo_reach ${MOBIMO_REACH_SOURCES})
add_library(mobimo::reach ALIAS mobimo_reach)
set_target_properties(mobimo_reach PROPERTIES EXPORT_NAME reach OUTPUT_NAME mobimo_reach)
target_link_libraries(mobimo_reach PUBLIC mobimo::core mobimo::collision
  PRIVATE TBB::tbb PkgConfig::HDF5)
mobimo_set_warnings(mobimo_reach)
