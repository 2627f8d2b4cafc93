# suffusion-fe-bench: speed against error of the FE application (fe_app/docs/validation.md).
# deal_ii_setup_target uses the plain signature of target_link_libraries: so does this.
add_executable(suffusion-fe-bench fe_bench.cpp)
target_link_libraries(suffusion-fe-bench suffusion_fe CLI11::CLI11)
deal_ii_setup_target(suffusion-fe-bench)
