# Benchmark executables: they print their figures; nothing here gates CI on time.
find_package(octomap REQUIRED)

add_executable(bench_map_update bench_map_update.cpp)
target_link_libraries(bench_map_update PRIVATE voxplore::core voxplore::sim_world ${OCTOMAP_LIBRARIES})
target_include_directories(bench_map_update SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
voxplore_set_warnings(bench_map_update)

add_executable(bench_distance_field bench_distance_field.cpp)
target_link_libraries(bench_distance_field PRIVATE voxplore::core)
voxplore_set_warnings(bench_distance_field)

add_executable(bench_lattice bench_lattice.cpp)
target_link_libraries(bench_lattice PRIVATE voxplore::core voxplore::lattice voxplore::sim_world)
voxplore_set_warnings(bench_lattice)


add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE voxplore::planning voxplore::mission voxplore::sim_world voxplore::sim_sensors)
voxplore_set_warnings(bench_planner)

find_package(embree 3 REQUIRED)
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE voxplore::core voxplore::control voxplore::sim_sensors voxplore::sim_vehicle voxplore::sim_world embree)
voxplore_set_warnings(bench_sim)

add_executable(bench_global_search bench_global_search.cpp)
target_link_libraries(bench_global_search PRIVATE voxplore::planning voxplore::sim_world voxplore::sim_sensors)
voxplore_set_warnings(bench_global_search)

add_executable(bench_nmpc bench_nmpc.cpp)
target_link_libraries(bench_nmpc PRIVATE voxplore::control voxplore::planning voxplore::sim_vehicle voxplore::sysid)
voxplore_set_warnings(bench_nmpc)

if(TARGET voxplore_map_tool)  # with the applications
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  add_executable(bench_real_camera bench_real_camera.cpp)
  target_link_libraries(bench_real_camera PRIVATE voxplore::map_tool voxplore::sim_world ${OpenCV_LIBS})
  target_include_directories(bench_real_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  voxplore_set_warnings(bench_real_camera)
endif()

# The serial MAVLink link: setpoint latency and bandwidth over a paced pseudo-terminal.
add_executable(bench_fc_link bench_fc_link.cpp)
target_link_libraries(bench_fc_link PRIVATE voxplore::links voxplore::sim_fc)
voxplore_set_warnings(bench_fc_link)
