# Speed against error of the material-point integration (a benchmark, not a test).
add_executable(suffusion-material-bench material_bench.cpp forward_euler.cpp)
target_link_libraries(suffusion-material-bench PRIVATE suffusion_point_driver)
