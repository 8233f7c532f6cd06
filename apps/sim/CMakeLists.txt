find_package(CLI11 REQUIRED)
add_executable(voxplore-sim main.cpp)
target_link_libraries(voxplore-sim PRIVATE voxplore::sim_sitl voxplore::sim_lcm voxplore::sim_eval voxplore::sim_world voxplore::sim_vehicle voxplore::sysid voxplore::planning voxplore::sim_campaign voxplore_app_common CLI11::CLI11)
target_compile_definitions(voxplore-sim PRIVATE
  VOXPLORE_SOURCE_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenes"
  VOXPLORE_SOURCE_SCRIPT_DIR="${PROJECT_SOURCE_DIR}/scripts")
voxplore_set_warnings(voxplore-sim)
install(TARGETS voxplore-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/voxplore/scenes)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_run.py ${PROJECT_SOURCE_DIR}/scripts/plot_report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/voxplore/scripts)
