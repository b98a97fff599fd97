# mobimo::manip: PTRM (road-map build, HDF5 storage, queries), the arm checker shared with the
# OMPL peer, the task-space controller and the manipulation skills.
find_package(TBB REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
find_package(ompl REQUIRED)
find_package(Boost REQUIRED COMPONENTS serialization filesystem system)
mobimo_add_module(manip)
target_include_directories(mobimo_manip SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(mobimo_manip PUBLIC mobimo::core mobimo::collision mobimo::plan
  PRIVATE TBB::tbb PkgConfig::HDF5 ${OMPL_LIBRARIES} Boost::serialization Boost::filesystem
          Boost::system)
if(TARGET mobimo::world)
  target_link_libraries(mobimo_manip PUBLIC mobimo::world)
  target_compile_definitions(mobimo_manip PUBLIC MOBIMO_MANIP_HAS_WORLD=1)
endif()
