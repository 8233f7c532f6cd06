# The onboard contract (DESIGN §2 msgs/, docs/onboard.md): LCM types, generated into the build
# tree by lcm-gen at build time (the generated headers are not committed), and the conversions
# between them and the library's types (voxplore::msgs), shared by voxplore-onboard and
# voxplore-sim --onboard.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

set(types header_t depth_image_t odometry_t vehicle_state_t reference_t planner_status_t
          map_summary_t mission_state_t operator_command_t command_ack_t sim_clock_t)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/include)
set(lcm_files "")
set(gen_headers "")
foreach(t IN LISTS types)
  list(APPEND lcm_files ${CMAKE_CURRENT_SOURCE_DIR}/${t}.lcm)
  list(APPEND gen_headers ${gen_dir}/voxplore_msgs/${t}.hpp)
endforeach()
# lcm-gen 1.3.1 fails when its output folder does not exist.
add_custom_command(
  OUTPUT ${gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${gen_dir} ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen: the onboard message types"
  VERBATIM)
add_custom_target(voxplore_msgs_gen DEPENDS ${gen_headers})

add_library(voxplore_msgs_types INTERFACE)
add_dependencies(voxplore_msgs_types voxplore_msgs_gen)
# LCM's include folders and library, without its -pthread compile flag (the suites share one
# precompiled header, built without it); threads are linked as everywhere else.
find_package(Threads REQUIRED)
target_include_directories(voxplore_msgs_types SYSTEM INTERFACE ${gen_dir} ${LCM_INCLUDE_DIRS})
target_link_libraries(voxplore_msgs_types INTERFACE ${LCM_LINK_LIBRARIES} Threads::Threads)

add_library(voxplore_msgs STATIC lcm_convert.cpp)
add_library(voxplore::msgs ALIAS voxplore_msgs)
target_include_directories(voxplore_msgs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_msgs PUBLIC voxplore_msgs_types voxplore::core voxplore::control)
voxplore_set_warnings(voxplore_msgs)
