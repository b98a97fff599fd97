# `cmake --install` puts headers, libraries, the CLI, the models and a package config so that
# another project can find_package(mobimo) and link mobimo::core (and every other module built).
include(CMakePackageConfigHelpers)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/mobimo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(MOBIMO_EXPORTED_TARGETS "")
set(MOBIMO_EXPORTED_MODULES "")
foreach(module IN LISTS MOBIMO_MODULES)
  if(TARGET mobimo_${module})
    list(APPEND MOBIMO_EXPORTED_TARGETS mobimo_${module})
    list(APPEND MOBIMO_EXPORTED_MODULES ${module})
  endif()
endforeach()
install(TARGETS ${MOBIMO_EXPORTED_TARGETS} EXPORT mobimoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT mobimoTargets NAMESPACE mobimo:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mobimo)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/mobimoConfig.cmake.in
  ${CMAKE_BINARY_DIR}/mobimoConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mobimo)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/mobimoConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/mobimoConfig.cmake ${CMAKE_BINARY_DIR}/mobimoConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mobimo)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/models DESTINATION ${CMAKE_INSTALL_DATADIR}/mobimo)
