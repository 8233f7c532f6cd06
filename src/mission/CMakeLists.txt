# voxplore::mission — the exploration mission state machine, with no clock or thread of its
# own: driven by the simulator's lockstep run and by the onboard binary.
add_library(voxplore_mission
  mission.cpp
  flight_supervisor.cpp
  geofence.cpp
)
add_library(voxplore::mission ALIAS voxplore_mission)
set_target_properties(voxplore_mission PROPERTIES EXPORT_NAME mission OUTPUT_NAME voxplore_mission)
target_include_directories(voxplore_mission PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(voxplore_mission PUBLIC voxplore::core voxplore::planning voxplore::control)
voxplore_set_warnings(voxplore_mission)
