find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest suite per component.
function(voxplore_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE voxplore::core voxplore::sim GTest::gtest_main)
  voxplore_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

voxplore_add_test(test_camera)
voxplore_add_test(test_pose)
voxplore_add_test(test_occupancy_map)
voxplore_add_test(test_depth_integrator)
voxplore_add_test(test_distance_field)
voxplore_add_test(test_map_io)

# An outside project links voxplore::core from an installed copy through find_package().
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DVOXPLORE_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_find_package PROPERTIES LABELS integration TIMEOUT 600)

# Lattice components.
function(voxplore_add_lattice_test name)
  voxplore_add_test(${name})
  target_link_libraries(${name} PRIVATE voxplore::lattice)
endfunction()
voxplore_add_lattice_test(test_lattice)
voxplore_add_lattice_test(test_frontier_scorer)
voxplore_add_lattice_test(test_goal_extractor)

# Simulator and control components.
voxplore_add_test(test_quadrotor)
voxplore_add_test(test_controller)
target_link_libraries(test_controller PRIVATE voxplore::control)

# Planning components.
voxplore_add_test(test_min_snap)
target_link_libraries(test_min_snap PRIVATE voxplore::planning)
voxplore_add_test(test_depth_camera)
voxplore_add_test(test_sensor_noise)
voxplore_add_test(test_scenes)
target_compile_definitions(test_scenes PRIVATE VOXPLORE_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenes")
voxplore_add_test(test_view_gain)
target_link_libraries(test_view_gain PRIVATE voxplore::planning)
voxplore_add_test(test_exploration_planner)
target_link_libraries(test_exploration_planner PRIVATE voxplore::planning)
voxplore_add_test(test_rrt_star_paths)
target_link_libraries(test_rrt_star_paths PRIVATE voxplore::planning)
voxplore_add_test(test_splat_planner)
target_link_libraries(test_splat_planner PRIVATE voxplore::planning)
