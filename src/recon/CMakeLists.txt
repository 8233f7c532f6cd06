# voxplore::recon — the reconstruction: sparse 3 cm TSDF, surface mesh and point cloud, the
# triangle mesh type and PLY files. Used by the onboard binary and by the simulator.
add_library(voxplore_recon
  triangle_mesh.cpp
  reconstruction_tsdf.cpp
  mesh_ply.cpp
)
add_library(voxplore::recon ALIAS voxplore_recon)
set_target_properties(voxplore_recon PROPERTIES EXPORT_NAME recon OUTPUT_NAME voxplore_recon)
target_include_directories(voxplore_recon PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(voxplore_recon PUBLIC voxplore::core PRIVATE Threads::Threads)
voxplore_set_warnings(voxplore_recon)
