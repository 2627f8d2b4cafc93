# suffusion-point: load paths with mixed strain/stress control. The logic is a library that the
# tests link; the executable only parses, calls and writes.
add_library(suffusion_point_driver mixed_control.cpp load_tests.cpp strength_measures.cpp)
target_include_directories(suffusion_point_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(suffusion_point_driver PUBLIC suffusion::material)

add_executable(suffusion-point main.cpp)
target_link_libraries(suffusion-point PRIVATE suffusion_point_driver nlohmann_json::nlohmann_json CLI11::CLI11)
