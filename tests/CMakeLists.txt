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
target_link_libraries(test_controller PRIVATE voxplore::control voxplore::planning)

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

# Reconstruction and its metrics.
voxplore_add_test(test_reconstruction)

voxplore_add_test(test_report)

# Closed-loop SITL run.
voxplore_add_test(test_exploration_run)
target_link_libraries(test_exploration_run PRIVATE yaml-cpp)

# voxplore-sim command line: bad input exits non-zero saying what is wrong and what is allowed;
# a short run writes every output, the plot included.
function(voxplore_cli_test name expect regex)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DARGS=${ARGN}" -DEXPECT=${expect} "-DREGEX=${regex}"
           "-DFILES=${VOXPLORE_CLI_FILES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_cli.cmake)
  set_tests_properties(${name} PROPERTIES LABELS integration TIMEOUT 600
                       ENVIRONMENT "VOXPLORE_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_cache")
endfunction()
set(sim_exe $<TARGET_FILE:voxplore-sim>)
set(cli_out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
voxplore_cli_test(cli_unknown_scene fail "unknown scene .atlantis. .known: maze, offices_a" ${sim_exe} --scene atlantis --out ${cli_out}/x)
voxplore_cli_test(cli_unknown_planner fail "unknown planner 'nbvp'; known planners: splat" ${sim_exe} --planner nbvp --out ${cli_out}/x)
voxplore_cli_test(cli_negative_budget fail "--time-budget -5 is out of range; allowed: \\(0, 1e6\\]" ${sim_exe} --time-budget -5 --out ${cli_out}/x)
voxplore_cli_test(cli_unwritable_out fail "cannot create the output folder '/proc/voxplore/run'.*pass a writable folder with --out" ${sim_exe} --out /proc/voxplore/run)
voxplore_cli_test(cli_bad_config fail "no_such.yaml: cannot open the run config file" ${sim_exe} --config ${cli_out}/no_such.yaml --out ${cli_out}/x)
voxplore_cli_test(cli_list ok "scenes: maze, offices_a.*planners: splat" ${sim_exe} --list)
set(VOXPLORE_CLI_FILES ${cli_out}/short/summary.json ${cli_out}/short/volume.csv ${cli_out}/short/iterations.csv
    ${cli_out}/short/trajectory.csv ${cli_out}/short/map.vxm ${cli_out}/short/occupied.ply ${cli_out}/short/volume.png)
voxplore_cli_test(cli_short_maze_run ok "\"scene\": \"maze\".*outputs in" ${sim_exe} --deterministic --time-budget 20 --quiet --out ${cli_out}/short)
unset(VOXPLORE_CLI_FILES)
