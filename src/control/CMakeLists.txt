add_library(voxplore_control
  box_lq.cpp
  controller.cpp
  geometric_controller.cpp
  mixer.cpp
  nmpc.cpp
  nmpc_controller.cpp
  quadrotor_params.cpp
)
add_library(voxplore::control ALIAS voxplore_control)
set_target_properties(voxplore_control PROPERTIES EXPORT_NAME control OUTPUT_NAME voxplore_control)
target_include_directories(voxplore_control PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(voxplore_control PUBLIC voxplore::core)
voxplore_set_warnings(voxplore_control)
