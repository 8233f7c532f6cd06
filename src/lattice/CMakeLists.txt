add_library(voxplore_lattice
  permutohedral_lattice.cpp
  frontier_scorer.cpp
  goal_extractor.cpp
)
add_library(voxplore::lattice ALIAS voxplore_lattice)
set_target_properties(voxplore_lattice PROPERTIES EXPORT_NAME lattice OUTPUT_NAME voxplore_lattice)
target_include_directories(voxplore_lattice PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(voxplore_lattice PUBLIC voxplore::core)
voxplore_set_warnings(voxplore_lattice)
set_source_files_properties(permutohedral_lattice.cpp PROPERTIES COMPILE_OPTIONS "-O3")
