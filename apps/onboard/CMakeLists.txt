# voxplore-onboard: the flight binary. Its logic (onboard_core), threads (onboard_runtime) and
# settings are a library so that the suites and the simulator's SITL tests drive them too.
find_package(CLI11 REQUIRED)
add_library(voxplore_onboard STATIC onboard_config.cpp onboard_core.cpp onboard_runtime.cpp runtime_clock.cpp)
add_library(voxplore::onboard ALIAS voxplore_onboard)
target_include_directories(voxplore_onboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_onboard PUBLIC voxplore::msgs voxplore::mission voxplore::planning voxplore::recon
                      voxplore_app_common voxplore::links)
voxplore_set_warnings(voxplore_onboard)

add_executable(voxplore-onboard main.cpp)
target_link_libraries(voxplore-onboard PRIVATE voxplore::onboard CLI11::CLI11)
voxplore_set_warnings(voxplore-onboard)
install(TARGETS voxplore-onboard RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
