# voxplore::viz — watching a run: the Foxglove WebSocket server (websocketpp on standalone
# asio, both header-only Debian packages, private to foxglove_server.cpp), the MCAP writer
# (zstd chunks: libzstd),
# the Foxglove schemas' JSON, and the live view that turns the run's state into messages.
find_package(nlohmann_json 3 REQUIRED)
find_path(VOXPLORE_WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)
find_path(VOXPLORE_ASIO_INCLUDE asio.hpp REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(voxplore_viz
  foxglove_json.cpp
  foxglove_server.cpp
  live_view.cpp
  mcap_writer.cpp
)
add_library(voxplore::viz ALIAS voxplore_viz)
set_target_properties(voxplore_viz PROPERTIES EXPORT_NAME viz OUTPUT_NAME voxplore_viz)
target_include_directories(voxplore_viz PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(voxplore_viz SYSTEM PRIVATE ${VOXPLORE_WEBSOCKETPP_INCLUDE} ${VOXPLORE_ASIO_INCLUDE})
target_link_libraries(voxplore_viz PUBLIC voxplore::core voxplore::lattice voxplore::planning
                      PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:PkgConfig::ZSTD> $<INSTALL_INTERFACE:zstd> Threads::Threads)
voxplore_set_warnings(voxplore_viz)
