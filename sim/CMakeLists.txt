# voxplore::sim — simulator components: analytic box worlds, meshes, quadrotor dynamics (ODE),
# Embree depth camera, sensor noise, scene files (YAML) with OBJ meshes and procedural
# generators of the FLYBO scenes.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(embree 3 REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(voxplore_sim
  box_world.cpp
  box_scenes.cpp
  mesh.cpp
  quadrotor.cpp
  depth_camera.cpp
  sensor_noise.cpp
  obj_loader.cpp
  scene.cpp
  scene_checks.cpp
  scene_generators.cpp
  exploration_run.cpp
  reconstruction.cpp
  recon_metrics.cpp
  ground_truth.cpp
  report.cpp
)
add_library(voxplore::sim ALIAS voxplore_sim)
target_include_directories(voxplore_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim PUBLIC voxplore::core voxplore::control voxplore::planning PRIVATE PkgConfig::ODE embree yaml-cpp)
voxplore_set_warnings(voxplore_sim)
