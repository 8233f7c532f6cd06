# Install rules and the exported CMake package: find_package(voxplore) gives voxplore::core, ::lattice, ::planning, ::control, ::mission, ::recon, ::sysid, ::mavlink, ::dronecan, ::links and ::viz.
include(CMakePackageConfigHelpers)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/voxplore DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS voxplore_core voxplore_recon voxplore_lattice voxplore_planning voxplore_control voxplore_mission voxplore_sysid voxplore_mavlink voxplore_dronecan voxplore_links voxplore_viz EXPORT voxploreTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT voxploreTargets NAMESPACE voxplore:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxplore)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/voxplore-config.cmake.in
  ${PROJECT_BINARY_DIR}/voxplore-config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxplore)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/voxplore-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/voxplore-config.cmake ${PROJECT_BINARY_DIR}/voxplore-config-version.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxplore)
