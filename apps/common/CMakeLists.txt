# What the applications share: strict YAML settings.
find_package(yaml-cpp REQUIRED)
add_library(voxplore_app_common STATIC yaml_fields.cpp)
target_include_directories(voxplore_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_app_common PUBLIC voxplore::core yaml-cpp)
voxplore_set_warnings(voxplore_app_common)
