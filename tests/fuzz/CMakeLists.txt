# The fuzz battery (fuzz_battery.py): every executable's numeric options, card keys and input files
# given hostile values; one test per tool so that ctest runs them side by side.
set(fuzz_tools suffusion-point suffusion-dem suffusion-calibrate)
if(TARGET suffusion-fe)
  list(APPEND fuzz_tools suffusion-fe)
endif()
foreach(tool ${fuzz_tools})
  add_test(NAME fuzz_${tool}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_battery.py ${tool}
                   --bin $<TARGET_FILE_DIR:${tool}> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/${tool})
  set_tests_properties(fuzz_${tool} PROPERTIES TIMEOUT 300)
endforeach()

# SIGINT and SIGTERM during long runs: exit 130/143, outputs complete or absent.
if(TARGET suffusion-fe)
  set(interrupt_fe --fe)
endif()
add_test(NAME interruption_leaves_outputs_complete_or_absent
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interruption_test.py
                 --bin $<TARGET_FILE_DIR:suffusion-point> --source ${PROJECT_SOURCE_DIR}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/interruption ${interrupt_fe})
set_tests_properties(interruption_leaves_outputs_complete_or_absent PROPERTIES TIMEOUT 300)
