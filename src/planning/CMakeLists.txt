add_library(voxplore_planning
  exploration_planner.cpp
  min_snap_trajectory.cpp
  view_gain.cpp
)
add_library(voxplore::planning ALIAS voxplore_planning)
set_target_properties(voxplore_planning PROPERTIES EXPORT_NAME planning OUTPUT_NAME voxplore_planning)
target_include_directories(voxplore_planning PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(voxplore_planning PUBLIC voxplore::core voxplore::lattice)
voxplore_set_warnings(voxplore_planning)
