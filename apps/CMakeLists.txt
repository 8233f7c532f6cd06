add_subdirectory(map_demo)
