# What the applications share: strict YAML settings, the viewer's command line.
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
add_library(voxplore_app_common STATIC yaml_fields.cpp viewer_cli.cpp)
target_include_directories(voxplore_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_app_common PUBLIC voxplore::core voxplore::viz yaml-cpp CLI11::CLI11)
voxplore_set_warnings(voxplore_app_common)
