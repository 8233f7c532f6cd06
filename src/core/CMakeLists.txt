add_library(voxplore_core
  atomic_file.cpp
  camera.cpp
  crc32.cpp
  depth_image.cpp
  depth_integrator.cpp
  distance_field.cpp
  map_config.cpp
  map_io.cpp
  memory_budget.cpp
  mapper.cpp
  occupancy_map.cpp
  odometry_buffer.cpp
  parallel.cpp
  pose.cpp
  validation.cpp
)
add_library(voxplore::core ALIAS voxplore_core)
set_target_properties(voxplore_core PROPERTIES EXPORT_NAME core OUTPUT_NAME voxplore_core)
target_include_directories(voxplore_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(voxplore_core PUBLIC Eigen3::Eigen PRIVATE Threads::Threads)
target_compile_features(voxplore_core PUBLIC cxx_std_17)
voxplore_set_warnings(voxplore_core)
# The per-pixel pass of the integrator is written to be vectorised; -O3 lets GCC do it
# (plain SSE2, no machine-specific flags).
set_source_files_properties(depth_integrator.cpp PROPERTIES COMPILE_OPTIONS "-O3")
