cmake_minimum_required(VERSION 3.18)
project(suffusion VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
endif()
find_package(GTest REQUIRED)
include(GoogleTest)
enable_testing()

# The version string every executable prints with --version.
set(SUFFUSION_VERSION ${PROJECT_VERSION})

add_subdirectory(material)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dem_calibration/CMakeLists.txt)
  add_subdirectory(dem_calibration)
endif()
# fe_app needs deal.II and arrives with its own issue; the material and DEM parts never depend on it.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fe_app/CMakeLists.txt)
  add_subdirectory(fe_app)
endif()
add_subdirectory(tests)
