# One folder per component; each registers its GoogleTest executables with gtest_discover_tests.
foreach(component material dem_calibration fe_app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
# The fuzz battery runs every executable, so it comes after all of them.
add_subdirectory(fuzz)
