add_subdirectory(map)
add_subdirectory(map_demo)
add_subdirectory(sim)
