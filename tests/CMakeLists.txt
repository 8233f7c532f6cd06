find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the viewer suites parse what they receive
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # and open zstd MCAP chunks
include(GoogleTest)

# One GoogleTest suite per component.
# Each suite links only the libraries of what it tests (the core's suites link neither Embree
# nor ODE): voxplore_add_test(name lib...).
# The suites share one precompiled header of GoogleTest, Eigen and the standard library (made
# once, with the first suite): on two cores this is most of a suite's compile time.
function(voxplore_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  voxplore_set_warnings(${name})
  if(NOT TARGET voxplore_test_pch)
    # An executable like the suites, so that it is compiled with their flags (-fPIE).
    add_executable(voxplore_test_pch ${CMAKE_CURRENT_SOURCE_DIR}/pch/test_pch.cpp)
    target_link_libraries(voxplore_test_pch PRIVATE voxplore::core GTest::gtest_main)
    voxplore_set_warnings(voxplore_test_pch)
    target_precompile_headers(voxplore_test_pch PRIVATE <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry>
                              <string> <vector> <memory> <map> <cmath> <functional>)
  endif()
  target_precompile_headers(${name} REUSE_FROM voxplore_test_pch)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

voxplore_add_test(test_camera voxplore::core)
voxplore_add_test(test_pose voxplore::core)
voxplore_add_test(test_occupancy_map voxplore::core)
voxplore_add_test(test_depth_integrator voxplore::core voxplore::sim_world)
voxplore_add_test(test_distance_field voxplore::core)
voxplore_add_test(test_map_io voxplore::core voxplore::sim_world)
voxplore_add_test(test_mapper voxplore::core voxplore::sim_world)
voxplore_add_test(test_mission voxplore::mission)
voxplore_add_test(test_flight_supervisor voxplore::mission)
voxplore_add_test(test_odometry_buffer voxplore::core)
voxplore_add_test(test_msgs voxplore::msgs)
voxplore_add_test(test_mavlink voxplore::mavlink)
voxplore_add_test(test_dronecan voxplore::dronecan)
voxplore_add_test(test_links voxplore::links)
voxplore_add_test(test_can_transport voxplore::links)
voxplore_add_test(test_dronecan_node voxplore::links)
voxplore_add_test(test_mcap_writer voxplore::viz PkgConfig::ZSTD)
voxplore_add_test(test_foxglove_json voxplore::viz nlohmann_json::nlohmann_json)
voxplore_add_test(test_foxglove_server voxplore::viz nlohmann_json::nlohmann_json)
voxplore_add_test(test_live_view voxplore::viz nlohmann_json::nlohmann_json PkgConfig::ZSTD)
target_compile_definitions(test_live_view PRIVATE VOXPLORE_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
voxplore_add_test(test_fc_link voxplore::links voxplore::sim_fc)
# The MAVLink codec against node-mavlink, an independent implementation (npm; installed into
# tests/interop/mavlink/node_modules by scripts/install-deps.sh, versions pinned there).
add_executable(mavlink_interop interop/mavlink/mavlink_interop.cpp)
target_link_libraries(mavlink_interop PRIVATE voxplore::mavlink)
voxplore_set_warnings(mavlink_interop)
find_program(VOXPLORE_NODE node)
if(NOT VOXPLORE_NODE)
  set(VOXPLORE_NODE node)  # the test fails naming it: scripts/install-deps.sh installs Node.js
endif()
add_test(NAME mavlink_interop_node_mavlink
  COMMAND ${VOXPLORE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/interop/mavlink/interop.mjs $<TARGET_FILE:mavlink_interop>
          ${CMAKE_CURRENT_BINARY_DIR}/mavlink_interop_work)
set_tests_properties(mavlink_interop_node_mavlink PROPERTIES LABELS interop TIMEOUT 120)
voxplore_add_test(test_onboard voxplore::onboard voxplore::sim_world yaml-cpp)
target_compile_definitions(test_onboard PRIVATE VOXPLORE_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
voxplore_add_test(test_core_helpers voxplore::core)

# An outside project links voxplore::core from an installed copy through find_package().
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DVOXPLORE_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_find_package PROPERTIES LABELS integration TIMEOUT 600)

# One-way dependencies: the libraries never include the simulator or the applications. The
# same script must fail on a library file that does (a planted include in a scratch copy).
add_test(NAME layout_one_way_dependencies
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_includes.cmake)
add_test(NAME layout_check_catches_a_sim_include
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/layout_work
          -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/layout/check_includes.cmake -P ${CMAKE_CURRENT_SOURCE_DIR}/layout/plant_include.cmake)
set_tests_properties(layout_one_way_dependencies layout_check_catches_a_sim_include PROPERTIES LABELS unit)

# Lattice components.
voxplore_add_test(test_lattice voxplore::lattice)
voxplore_add_test(test_frontier_scorer voxplore::lattice)
voxplore_add_test(test_goal_extractor voxplore::lattice)

# Simulator and control components.
voxplore_add_test(test_quadrotor voxplore::sim_vehicle voxplore::sim_world)
voxplore_add_test(test_controller voxplore::control voxplore::planning voxplore::sim_vehicle)
voxplore_add_test(test_nmpc voxplore::control voxplore::planning voxplore::sim_vehicle voxplore::sysid)
voxplore_add_test(test_sysid voxplore::sysid)

# Planning components.
voxplore_add_test(test_min_snap voxplore::planning)
voxplore_add_test(test_depth_camera voxplore::sim_sensors voxplore::sim_world)
voxplore_add_test(test_sensor_noise voxplore::sim_sensors voxplore::sim_world)
voxplore_add_test(test_scenes voxplore::sim_world)
target_compile_definitions(test_scenes PRIVATE VOXPLORE_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenes")
voxplore_add_test(test_view_gain voxplore::planning)
voxplore_add_test(test_exploration_planner voxplore::planning)
voxplore_add_test(test_rrt_star_paths voxplore::planning)
voxplore_add_test(test_frontier_reachability voxplore::planning)
voxplore_add_test(test_splat_planner voxplore::planning voxplore::sim_world voxplore::sim_sensors)
voxplore_add_test(test_classic_planner voxplore::planning)
voxplore_add_test(test_rapid_planner voxplore::planning voxplore::mission)
voxplore_add_test(test_esm_tree voxplore::planning)
voxplore_add_test(test_esm_gain voxplore::planning)
voxplore_add_test(test_octomap_view voxplore::planning)
voxplore_add_test(test_nbvp voxplore::planning)
voxplore_add_test(test_aep voxplore::planning)
voxplore_add_test(test_velocity_follower voxplore::planning)

# Reconstruction and its metrics.
voxplore_add_test(test_reconstruction voxplore::recon voxplore::sim_eval voxplore::sim_sensors voxplore::sim_world)

voxplore_add_test(test_report voxplore::sim_eval yaml-cpp)
target_compile_definitions(test_report PRIVATE VOXPLORE_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
voxplore_add_test(test_run_outputs voxplore::sim_eval voxplore::sysid yaml-cpp)
target_compile_definitions(test_run_outputs PRIVATE VOXPLORE_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
voxplore_add_test(test_fuzz_inputs voxplore_fuzz_harnesses)
target_compile_definitions(test_fuzz_inputs PRIVATE VOXPLORE_FUZZ_DIR="${PROJECT_SOURCE_DIR}/fuzz")
voxplore_add_test(test_observable_volume voxplore::sim_eval voxplore::sim_world)
voxplore_add_test(test_campaign voxplore::sim_campaign nlohmann_json::nlohmann_json)

# Closed-loop SITL run.
voxplore_add_test(test_exploration_run voxplore::sim_sitl voxplore::sim_world voxplore::sim_eval yaml-cpp)
target_compile_definitions(test_exploration_run PRIVATE VOXPLORE_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenes")

if(VOXPLORE_BUILD_E2E_TESTS)
# voxplore-sim campaign end to end (docs/campaign.md): the pool, the restart, a killed
# campaign, the Slurm array's tasks run by hand, status and collect.
add_test(NAME campaign_end_to_end
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign/campaign_e2e.sh $<TARGET_FILE:voxplore-sim> ${CMAKE_CURRENT_BINARY_DIR}/campaign_e2e)
set_tests_properties(campaign_end_to_end PROPERTIES LABELS e2e TIMEOUT 600)
# The campaign as a job array on a real single-node Slurm started by the test (skips, saying
# why, where its daemons cannot start).
add_test(NAME campaign_on_slurm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign/slurm_e2e.sh $<TARGET_FILE:voxplore-sim> ${CMAKE_CURRENT_BINARY_DIR}/campaign_slurm)
set_tests_properties(campaign_on_slurm PROPERTIES LABELS e2e TIMEOUT 900 SKIP_RETURN_CODE 77)
# The viewer (voxplore::viz) against @foxglove/ws-protocol and @mcap/core (npm; installed into
# tests/interop/foxglove/node_modules by scripts/install-deps.sh, versions pinned there): a
# test_room run served live and recorded, a client that never reads, a client sending garbage.
add_test(NAME viewer_interop_foxglove
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interop/foxglove/sim_viewer_test.sh $<TARGET_FILE:voxplore-sim> ${VOXPLORE_NODE}
          ${CMAKE_CURRENT_BINARY_DIR}/viewer_interop_work)
set_tests_properties(viewer_interop_foxglove PROPERTIES LABELS "e2e;interop" TIMEOUT 300)
# The onboard binary flying the SITL run in real time (over memq:// in one process, and over
# udpm between the two binaries): one at a time (a lock of their own), beside the other suites.
# A loaded machine is part of what they test: a simulation that falls behind the wall clock
# moves its stamps forward, and the onboard binary counts its overruns and flies on.
add_executable(test_onboard_sitl test_onboard_sitl.cpp)
target_link_libraries(test_onboard_sitl PRIVATE voxplore::onboard voxplore::sim_lcm voxplore::sim_eval voxplore::sim_world
                      voxplore::sim_fc yaml-cpp GTest::gtest_main)
target_compile_definitions(test_onboard_sitl PRIVATE VOXPLORE_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenes"
                          VOXPLORE_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
voxplore_set_warnings(test_onboard_sitl)
gtest_discover_tests(test_onboard_sitl DISCOVERY_TIMEOUT 60 PROPERTIES LABELS e2e RESOURCE_LOCK realtime TIMEOUT 400)
add_test(NAME onboard_two_processes_over_udpm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/onboard/two_process.sh $<TARGET_FILE:voxplore-sim> $<TARGET_FILE:voxplore-onboard>
          ${CMAKE_CURRENT_BINARY_DIR}/onboard_two_process)
set_tests_properties(onboard_two_processes_over_udpm PROPERTIES LABELS e2e RESOURCE_LOCK realtime TIMEOUT 400 SKIP_RETURN_CODE 77)
add_test(NAME onboard_two_processes_over_can
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/onboard/two_process.sh $<TARGET_FILE:voxplore-sim> $<TARGET_FILE:voxplore-onboard>
          ${CMAKE_CURRENT_BINARY_DIR}/onboard_two_process_can can)
set_tests_properties(onboard_two_processes_over_can PROPERTIES LABELS e2e RESOURCE_LOCK realtime TIMEOUT 400 SKIP_RETURN_CODE 77)
endif()

if(TARGET voxplore-map)  # the applications may be left out (-DVOXPLORE_BUILD_APPS=OFF)
  # voxplore-map on sequences the test renders and writes in the TUM and 7-Scenes layouts.
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  voxplore_add_test(test_map_tool voxplore::map_tool voxplore::sim_world ${OpenCV_LIBS} yaml-cpp)
  target_include_directories(test_map_tool SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(test_map_tool PRIVATE VOXPLORE_MAP_BIN="$<TARGET_FILE:voxplore-map>"
                                                   VOXPLORE_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
  add_dependencies(test_map_tool voxplore-map)
endif()

if(TARGET voxplore-sim)  # the applications may be left out (-DVOXPLORE_BUILD_APPS=OFF)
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
voxplore_cli_test(cli_unknown_planner fail "unknown planner 'fuel'; known planners: aep, classic, esm_ipp, esm_recon, nbvp, rapid, splat" ${sim_exe} --planner fuel --out ${cli_out}/x)
voxplore_cli_test(cli_negative_budget fail "--time-budget -5 is out of range; allowed: \\(0, 1e6\\]" ${sim_exe} --time-budget -5 --out ${cli_out}/x)
voxplore_cli_test(cli_unwritable_out fail "cannot create the output folder '/proc/voxplore/run'.*pass a writable folder with --out" ${sim_exe} --out /proc/voxplore/run)
voxplore_cli_test(cli_bad_config fail "no_such.yaml: cannot open the run config file" ${sim_exe} --config ${cli_out}/no_such.yaml --out ${cli_out}/x)
voxplore_cli_test(cli_unknown_option fail "The following argument was not expected: --no-such-flag|no-such-flag" ${sim_exe} --no-such-flag)
voxplore_cli_test(cli_report_without_runs fail "runs is required|runs: " ${sim_exe} report)
# The SITL options: a rate factor without pacing, out of range; an emulated flight controller
# without the onboard binary, an unknown autopilot, a baud rate no UART has.
voxplore_cli_test(cli_rate_factor_needs_pacing fail "--rate-factor paces a run: it needs --realtime, --onboard" ${sim_exe} --rate-factor 0.5 --out ${cli_out}/x)
voxplore_cli_test(cli_rate_factor_out_of_range fail "rate_factor = 500 is out of range; allowed: \\[0.01, 100\\]" ${sim_exe} --realtime --rate-factor 500 --out ${cli_out}/x)
voxplore_cli_test(cli_fc_needs_onboard fail "--fc emulates the flight controller of SITL over MAVLink: it needs --onboard" ${sim_exe} --fc px4 --out ${cli_out}/x)
voxplore_cli_test(cli_fc_unknown fail "--fc: inav not in|inav" ${sim_exe} --fc inav --onboard)
voxplore_cli_test(cli_fc_bad_baud fail "--fc-baud 12345 is not a standard serial rate" ${sim_exe} --onboard --fc px4 --fc-baud 12345 --lcm-url memq:// --out ${cli_out}/x)
# A scene box too large to map is refused before anything is allocated, naming the voxel
# count, the bytes needed and the limit: the machine's memory, or an address-space limit.
set(huge_scene ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/huge_box.yaml)
voxplore_cli_test(cli_huge_box_refused fail "4500 x 4500 x 150 = 3037500000 voxels .30 bytes each in the run's grids.; the run needs about 91.4 GB; "
                  ${sim_exe} --scene ${huge_scene} --out ${cli_out}/huge)
# A budget of 1e6 s with a 1 ms volume period would log 10⁹ samples: refused up front too.
voxplore_cli_test(cli_huge_log_refused fail "and [0-9.]+ GB of time series; the run needs about"
                  ${sim_exe} --scene test_room --config ${CMAKE_CURRENT_SOURCE_DIR}/data/huge_log.yaml --out ${cli_out}/huge_log)
voxplore_cli_test(cli_huge_box_refused_under_ulimit fail "3037500000 voxels.*the address-space limit .ulimit -v. of 6 GB"
                  sh -c "ulimit -v 5859375 && exec \"$0\" --scene \"$1\" --out \"$2\"" ${sim_exe} ${huge_scene} ${cli_out}/huge)
# Out of memory past the grid check (the ground truth of the MAZE under 500 MB) is an error
# with a message and exit code 2, not an abort. A cache of its own, empty: a cached ground
# truth would fit.
voxplore_cli_test(cli_out_of_memory_is_an_error fail "error: out of memory"
                  sh -c "rm -rf \"$2\" && ulimit -v 500000 && VOXPLORE_CACHE_DIR=\"$2\" exec \"$0\" --deterministic --time-budget 5 --quiet --no-plot --out \"$1\""
                  ${sim_exe} ${cli_out}/oom ${CMAKE_CURRENT_BINARY_DIR}/cli_cache_oom)
voxplore_cli_test(cli_list ok "scenes: maze, offices_a.*planners: aep, classic, esm_ipp, esm_recon, nbvp, rapid, splat" ${sim_exe} --list)
# The identification flight writes its log; the fit reads it and writes a run config for the
# NMPC; a malformed log is refused naming the line.
voxplore_cli_test(cli_sysid_flight ok "identification flight .60 s, seed 2. logged to" ${sim_exe} --sysid-flight ${cli_out}/sysid.csv --seed 2)
set_tests_properties(cli_sysid_flight PROPERTIES FIXTURES_SETUP sysid_log)
set(VOXPLORE_CLI_FILES ${cli_out}/sysid_nmpc.yaml)
voxplore_cli_test(cli_sysid_fit ok "roll:  tau 0\\.1[0-9]+ .*pitch: tau 0\\.1[0-9]+ .*run config in" ${sim_exe} sysid ${cli_out}/sysid.csv --yaml ${cli_out}/sysid_nmpc.yaml)
unset(VOXPLORE_CLI_FILES)
set_tests_properties(cli_sysid_fit PROPERTIES FIXTURES_REQUIRED sysid_log)
voxplore_cli_test(cli_sysid_bad_log fail "bad_log.csv:1: the header must be 't_s,roll_cmd_rad" ${sim_exe} sysid ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_log.csv)
set(VOXPLORE_CLI_FILES ${cli_out}/short/summary.json ${cli_out}/short/volume.csv ${cli_out}/short/iterations.csv
    ${cli_out}/short/trajectory.csv ${cli_out}/short/map.vxm ${cli_out}/short/occupied.ply ${cli_out}/short/volume.png)
voxplore_cli_test(cli_short_maze_run ok "\"scene\": \"maze\".*outputs in" ${sim_exe} --deterministic --time-budget 20 --quiet --out ${cli_out}/short)
unset(VOXPLORE_CLI_FILES)
# voxplore-sim report's report.html as a person sees it: Debian's chromium, headless, driven by
# playwright-core (npm; installed into tests/report/node_modules by scripts/install-deps.sh,
# versions pinned there) over a fixture campaign the script writes: the tables and figures
# visible, a clicked header sorting. The screenshot stays in report_in_browser/report.png.
# Skips (77), saying why, where Node.js or chromium cannot start.
add_test(NAME report_in_browser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/report_in_browser.sh $<TARGET_FILE:voxplore-sim> ${VOXPLORE_NODE}
          ${CMAKE_CURRENT_BINARY_DIR}/report_in_browser)
set_tests_properties(report_in_browser PROPERTIES LABELS "integration;browser" TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()
