# The simulator, by role (DESIGN §2). Each role is its own library so that a test links only
# what it tests: the world builds without Embree or ODE.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(embree 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# sim/world — scene files (YAML), OBJ meshes, procedural generators of the FLYBO scenes,
# analytic box worlds, scene checks.
add_library(voxplore_sim_world
  world/box_world.cpp
  world/cache_file.cpp
  world/box_scenes.cpp
  world/obj_loader.cpp
  world/scene.cpp
  world/scene_checks.cpp
  world/scene_generators.cpp
  world/generators/kit.cpp
  world/generators/props.cpp
  world/generators/maze.cpp
  world/generators/offices.cpp
  world/generators/facility.cpp
  world/generators/warehouse.cpp
  world/generators/platform.cpp
  world/generators/powerplant.cpp
)
add_library(voxplore::sim_world ALIAS voxplore_sim_world)
target_include_directories(voxplore_sim_world PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim_world PUBLIC voxplore::core voxplore::recon PRIVATE yaml-cpp)
voxplore_set_warnings(voxplore_sim_world)

# sim/sensors — the Embree depth camera, depth and odometry noise.
add_library(voxplore_sim_sensors
  sensors/depth_camera.cpp
  sensors/sensor_noise.cpp
)
add_library(voxplore::sim_sensors ALIAS voxplore_sim_sensors)
target_include_directories(voxplore_sim_sensors PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim_sensors PUBLIC voxplore::core voxplore::recon PRIVATE embree Threads::Threads)
voxplore_set_warnings(voxplore_sim_sensors)

# sim/vehicle — the ODE quadrotor.
add_library(voxplore_sim_vehicle
  vehicle/attitude_loop.cpp
  vehicle/quadrotor.cpp
  vehicle/sysid_flight.cpp
)
add_library(voxplore::sim_vehicle ALIAS voxplore_sim_vehicle)
target_include_directories(voxplore_sim_vehicle PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim_vehicle PUBLIC voxplore::core voxplore::recon voxplore::control voxplore::sysid voxplore::sim_world
                      PRIVATE PkgConfig::ODE)
voxplore_set_warnings(voxplore_sim_vehicle)

# sim/vehicle — the emulated flight controllers (MAVLink: PX4 offboard, ArduCopter guided);
# apart from the ODE quadrotor, so that their tests link neither ODE nor Embree.
add_library(voxplore_sim_fc
  vehicle/fc_emulator.cpp
  vehicle/fc_sitl.cpp
)
add_library(voxplore::sim_fc ALIAS voxplore_sim_fc)
target_include_directories(voxplore_sim_fc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim_fc PUBLIC voxplore::core voxplore::control voxplore::links)
voxplore_set_warnings(voxplore_sim_fc)

# sim/eval — observable volume, ground truth, reconstruction metrics, run outputs, reports.
add_library(voxplore_sim_eval
  eval/ground_truth.cpp
  eval/observable_volume.cpp
  eval/recon_metrics.cpp
  eval/report.cpp
  eval/report_figures.cpp
  eval/report_html.cpp
  eval/report_svg.cpp
  eval/run_outputs.cpp
)
add_library(voxplore::sim_eval ALIAS voxplore_sim_eval)
target_include_directories(voxplore_sim_eval PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim_eval PUBLIC voxplore::core voxplore::recon voxplore::sim_world
                      PRIVATE voxplore::sim_sensors Threads::Threads)
voxplore_set_warnings(voxplore_sim_eval)

# sim/sitl — the lockstep run: world + sensors + vehicle + clock driving the mission.
add_library(voxplore_sim_sitl
  sitl/run_config.cpp
  sitl/exploration_run.cpp
)
add_library(voxplore::sim_sitl ALIAS voxplore_sim_sitl)
target_include_directories(voxplore_sim_sitl PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim_sitl
  PUBLIC voxplore::core voxplore::recon voxplore::planning voxplore::control voxplore::mission voxplore::sim_world voxplore::sim_eval
         voxplore::sim_fc voxplore::viz
  PRIVATE voxplore::sim_sensors voxplore::sim_vehicle yaml-cpp)
voxplore_set_warnings(voxplore_sim_sitl)

# sim/campaign — planners × scenes × seeds of voxplore-sim runs in their own processes:
# the grid, resumable atomic run folders, a local pool of workers, Slurm job arrays.
find_package(nlohmann_json 3 REQUIRED)
add_library(voxplore_sim_campaign campaign/campaign.cpp)
add_library(voxplore::sim_campaign ALIAS voxplore_sim_campaign)
target_include_directories(voxplore_sim_campaign PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim_campaign PUBLIC voxplore::core PRIVATE yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
voxplore_set_warnings(voxplore_sim_campaign)

# voxplore::sim_lcm — the SITL link to voxplore-onboard over LCM (the onboard contract).
add_library(voxplore_sim_lcm sitl/lcm_onboard_link.cpp)
add_library(voxplore::sim_lcm ALIAS voxplore_sim_lcm)
target_include_directories(voxplore_sim_lcm PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim_lcm PUBLIC voxplore::sim_sitl voxplore::msgs)
voxplore_set_warnings(voxplore_sim_lcm)
