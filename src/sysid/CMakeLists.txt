# Identification of the flight controller's attitude loop (Ceres stays private: no Ceres
# header is public). Built for the applications and tests; not yet part of the installed package.
find_package(Ceres REQUIRED)
add_library(voxplore_sysid attitude_sysid.cpp)
add_library(voxplore::sysid ALIAS voxplore_sysid)
target_include_directories(voxplore_sysid PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(voxplore_sysid PUBLIC voxplore::core PRIVATE Ceres::ceres)
voxplore_set_warnings(voxplore_sysid)
