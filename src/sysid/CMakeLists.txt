# Identification of the flight controller's attitude loop. Ceres stays private (no Ceres
# header is public); the installed package finds it again for the link (voxplore-config.cmake).
find_package(Ceres REQUIRED)
add_library(voxplore_sysid attitude_sysid.cpp)
add_library(voxplore::sysid ALIAS voxplore_sysid)
set_target_properties(voxplore_sysid PROPERTIES EXPORT_NAME sysid OUTPUT_NAME voxplore_sysid)
target_include_directories(voxplore_sysid PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(voxplore_sysid PUBLIC voxplore::core PRIVATE Ceres::ceres)
voxplore_set_warnings(voxplore_sysid)
