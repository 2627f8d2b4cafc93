# Tests of the compact DEM (dem_calibration/). Each executable is registered with gtest_discover_tests.
foreach(name contact_law sample protocol determinism command_line)
  add_executable(dem_test_${name} test_${name}.cpp)
  target_link_libraries(dem_test_${name} PRIVATE suffusion::dem GTest::gtest_main)
  gtest_discover_tests(dem_test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240 ENVIRONMENT "OMP_NUM_THREADS=1")
endforeach()
target_compile_definitions(dem_test_command_line PRIVATE SUFFUSION_DEM_EXECUTABLE="$<TARGET_FILE:suffusion-dem>")
add_dependencies(dem_test_command_line suffusion-dem)
