add_library(voxplore_planning
  exploration_planner.cpp
  builtin_planners.cpp
  min_snap_trajectory.cpp
  velocity_follower.cpp
  path_to_trajectory.cpp
  return_path.cpp
  frontier_reachability.cpp
  rrt_star_paths.cpp
  view_gain.cpp
  planners/splat_planner.cpp
  planners/classic_planner.cpp
  planners/rapid_planner.cpp
  esm_gain.cpp
  esm_tree.cpp
  planners/esm_ipp_planner.cpp
  planners/esm_recon_planner.cpp
  octomap_view.cpp
  planners/nbvp_planner.cpp
  planners/aep_planner.cpp
)
add_library(voxplore::planning ALIAS voxplore_planning)
set_target_properties(voxplore_planning PROPERTIES EXPORT_NAME planning OUTPUT_NAME voxplore_planning)
target_include_directories(voxplore_planning PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# OMPL stays private (no OMPL header is public). Its CMake package also lists Boost libraries
# that libompl.so already depends on and that Debian ships only with their -dev packages, so
# link the OMPL library itself.
find_package(ompl REQUIRED)
find_library(VOXPLORE_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS} REQUIRED)
target_include_directories(voxplore_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
# OctoMap (NBVP and AEP's map) stays private as well: no OctoMap header is public.
find_package(octomap REQUIRED)
target_include_directories(voxplore_planning SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(voxplore_planning PUBLIC voxplore::core voxplore::lattice PRIVATE ${VOXPLORE_OMPL_LIBRARY} ${OCTOMAP_LIBRARIES})
voxplore_set_warnings(voxplore_planning)
