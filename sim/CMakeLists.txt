# voxplore::sim — simulator components: scenes, analytic box worlds, quadrotor dynamics (ODE).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

add_library(voxplore_sim
  box_world.cpp
  box_scenes.cpp
  mesh.cpp
  quadrotor.cpp
)
add_library(voxplore::sim ALIAS voxplore_sim)
target_include_directories(voxplore_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim PUBLIC voxplore::core voxplore::control PRIVATE PkgConfig::ODE)
voxplore_set_warnings(voxplore_sim)
