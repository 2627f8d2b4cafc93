# The deal.II embankment application. deal.II's headers stay here: material/ never sees them.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)

# The application as a library that the tests and benchmarks link; templates on dim are
# instantiated for 2 and 3 in these files only.
add_library(suffusion_fe STATIC
  src/scene.cpp
  src/geometry.cpp
  src/fields.cpp
  src/material_bridge.cpp
  src/equilibrium.cpp
  src/step_control.cpp
  src/gravity.cpp
  src/erosion.cpp
  src/limit_path.cpp
  src/strength_reduction.cpp
  src/summary.cpp
  src/output.cpp
  src/simulation.cpp
)
target_include_directories(suffusion_fe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# deal_ii_setup_target uses the plain signature of target_link_libraries: so do these lines.
target_link_libraries(suffusion_fe suffusion::material nlohmann_json::nlohmann_json)
target_compile_definitions(suffusion_fe PUBLIC
  SUFFUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
deal_ii_setup_target(suffusion_fe)

add_executable(suffusion-fe src/main.cpp)
target_link_libraries(suffusion-fe suffusion_fe CLI11::CLI11)
deal_ii_setup_target(suffusion-fe)

add_subdirectory(bench)
