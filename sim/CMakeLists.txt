# voxplore::sim — simulator components. For now the analytic box world used by the map demo,
# tests and benchmarks; the mesh scenes, Embree camera and ODE dynamics join it later.
add_library(voxplore_sim box_world.cpp box_scenes.cpp mesh.cpp)
add_library(voxplore::sim ALIAS voxplore_sim)
target_include_directories(voxplore_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(voxplore_sim PUBLIC voxplore::core)
voxplore_set_warnings(voxplore_sim)
