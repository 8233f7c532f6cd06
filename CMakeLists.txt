cmake_minimum_required(VERSION 3.16)
project(voxplore VERSION 0.1.0 DESCRIPTION "Autonomous drone exploration and 3D reconstruction" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VOXPLORE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VOXPLORE_BUILD_E2E_TESTS "Build the real-time end-to-end flights of the onboard binary (label e2e)" ON)
option(VOXPLORE_BUILD_BENCH "Build the benchmark executables" ON)
option(VOXPLORE_BUILD_APPS "Build the applications" ON)
option(VOXPLORE_FUZZ "Build the libFuzzer harnesses fuzz_<name> (clang; scripts/fuzz.sh)" OFF)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(VoxploreWarnings)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(src/core)
add_subdirectory(src/recon)
add_subdirectory(src/lattice)
add_subdirectory(src/planning)
add_subdirectory(src/control)
add_subdirectory(src/mission)
add_subdirectory(src/sysid)
add_subdirectory(src/links)
add_subdirectory(src/viz)
add_subdirectory(msgs)  # the onboard contract (LCM): voxplore-onboard and voxplore-sim --onboard
add_subdirectory(sim)

if(VOXPLORE_BUILD_APPS)
  add_subdirectory(apps)
endif()
add_subdirectory(fuzz)  # after apps: the dataset readers' harness needs apps/map
if(VOXPLORE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VOXPLORE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(VoxploreInstall)
