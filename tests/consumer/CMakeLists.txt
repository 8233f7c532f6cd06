# A project outside voxplore that uses it as a user would.
cmake_minimum_required(VERSION 3.16)
project(voxplore_consumer LANGUAGES CXX)
find_package(voxplore 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE voxplore::core voxplore::lattice voxplore::planning voxplore::mission voxplore::recon voxplore::sysid voxplore::viz)
