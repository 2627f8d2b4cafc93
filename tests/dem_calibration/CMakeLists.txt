# Tests of the compact DEM (dem_calibration/). Each executable is registered with gtest_discover_tests.
foreach(name contact_law sample protocol determinism command_line)
  add_executable(dem_test_${name} test_${name}.cpp)
  target_link_libraries(dem_test_${name} PRIVATE suffusion::dem GTest::gtest_main)
  gtest_discover_tests(dem_test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240 ENVIRONMENT "OMP_NUM_THREADS=1")
endforeach()
target_compile_definitions(dem_test_command_line PRIVATE SUFFUSION_DEM_EXECUTABLE="$<TARGET_FILE:suffusion-dem>")
add_dependencies(dem_test_command_line suffusion-dem)

# suffusion-calibrate: the fit (library) and the executable's handling of bad input.
add_executable(calibration_test_fit test_calibration_fit.cpp)
target_link_libraries(calibration_test_fit PRIVATE suffusion::calibration GTest::gtest_main)
gtest_discover_tests(calibration_test_fit DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
add_executable(calibration_test_targets test_calibration_targets.cpp)
target_link_libraries(calibration_test_targets PRIVATE suffusion::calibration GTest::gtest_main)
gtest_discover_tests(calibration_test_targets DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
add_executable(calibration_test_command_line test_calibration_command_line.cpp)
target_link_libraries(calibration_test_command_line PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(calibration_test_command_line PRIVATE
  SUFFUSION_CALIBRATE_EXECUTABLE="$<TARGET_FILE:suffusion-calibrate>"
  SUFFUSION_POINT_EXECUTABLE="$<TARGET_FILE:suffusion-point>"
  SUFFUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(calibration_test_command_line suffusion-calibrate suffusion-point)
gtest_discover_tests(calibration_test_command_line DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The committed verification table (the law against the DEM's extractions) is regenerated from the
# committed campaign and cards and must match cell by cell.
add_test(NAME dem_verification_table_is_current
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_verification_table.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:suffusion-point> ${CMAKE_CURRENT_BINARY_DIR}/verification)
set_tests_properties(dem_verification_table_is_current PROPERTIES TIMEOUT 120)

# The whole chain on 300 spheres with the real executables (pack, triaxials, extractions,
# calibration, verification table), so that it cannot rot; checks what must hold, not numbers.
add_test(NAME dem_reduced_pipeline
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reduced_pipeline.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:suffusion-point> ${CMAKE_CURRENT_BINARY_DIR}/reduced_pipeline)
set_tests_properties(dem_reduced_pipeline PROPERTIES TIMEOUT 300)
