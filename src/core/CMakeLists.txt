mobimo_add_module(core)
target_link_libraries(mobimo_core PUBLIC Eigen3::Eigen PRIVATE PkgConfig::URDFDOM pugixml::pugixml)
