# suffusion-calibrate: the fit of the Chang–Hicher card to drained triaxials. Only this tool
# needs Ceres; the library is what the tests link, the executable parses and writes.
find_package(Ceres REQUIRED)

add_library(suffusion_calibration STATIC
  triaxial_curve.cpp
  calibration_test.cpp
  fit_keys.cpp
  least_squares.cpp
  fit_problem.cpp
  scalar_targets.cpp
  target_fit_problem.cpp
  report_writer.cpp)
add_library(suffusion::calibration ALIAS suffusion_calibration)
target_include_directories(suffusion_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(suffusion_calibration PUBLIC suffusion_point_driver nlohmann_json::nlohmann_json
                                                   Ceres::ceres)
target_compile_definitions(suffusion_calibration PRIVATE SUFFUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(suffusion-calibrate main.cpp)
target_link_libraries(suffusion-calibrate PRIVATE suffusion::calibration CLI11::CLI11)
