# The compact DEM: library (dem/), command-line tool (tools/), the calibration of the Chang–Hicher
# card on its triaxials (calibrate/), benchmark (bench/).
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(suffusion_dem STATIC
  dem/src/particles.cpp
  dem/src/contact_law.cpp
  dem/src/neighbour_list.cpp
  dem/src/walls.cpp
  dem/src/integrator.cpp
  dem/src/scene.cpp
  dem/src/measures.cpp
  dem/src/checkpoint.cpp
  dem/src/vtk_writer.cpp
  dem/src/grading.cpp
  dem/src/generation.cpp
  dem/src/protocol.cpp
  dem/src/compaction.cpp
  dem/src/triaxial.cpp
  dem/src/extraction.cpp)
add_library(suffusion::dem ALIAS suffusion_dem)
target_include_directories(suffusion_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dem/include)
target_link_libraries(suffusion_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX suffusion::tools)
target_compile_options(suffusion_dem PRIVATE $<$<CONFIG:Release>:-O3>)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
add_subdirectory(calibrate)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
