add_executable(suffusion-dem suffusion_dem.cpp)
target_link_libraries(suffusion-dem PRIVATE suffusion::dem nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(suffusion-dem PRIVATE SUFFUSION_VERSION="${SUFFUSION_VERSION}")
