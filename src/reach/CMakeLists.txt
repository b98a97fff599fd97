find_package(TBB REQUIRED)
# FindHDF5 needs the C language enabled; Debian's hdf5.pc gives the serial C library directly.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
mobimo_add_module(reach)
target_link_libraries(mobimo_reach PUBLIC mobimo::core mobimo::collision
  PRIVATE TBB::tbb PkgConfig::HDF5)
# reach_report.cpp: the commands' results as JSON, and scene worlds for stance queries
target_link_libraries(mobimo_reach PUBLIC mobimo::scene nlohmann_json::nlohmann_json)
