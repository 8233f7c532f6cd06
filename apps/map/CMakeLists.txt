# voxplore-map: recorded depth sequences (TUM RGB-D, 7-Scenes) into the occupancy map and the
# reconstruction. The readers and the run are a library so that the tests drive them too.
find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
find_package(yaml-cpp REQUIRED)
add_library(voxplore_map_tool STATIC rgbd_dataset.cpp map_tool.cpp)
add_library(voxplore::map_tool ALIAS voxplore_map_tool)
target_include_directories(voxplore_map_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(voxplore_map_tool SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(voxplore_map_tool PUBLIC voxplore::core voxplore::recon PRIVATE ${OpenCV_LIBS} voxplore_app_common)
voxplore_set_warnings(voxplore_map_tool)

add_executable(voxplore-map main.cpp)
target_link_libraries(voxplore-map PRIVATE voxplore::map_tool CLI11::CLI11)
voxplore_set_warnings(voxplore-map)
install(TARGETS voxplore-map RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
