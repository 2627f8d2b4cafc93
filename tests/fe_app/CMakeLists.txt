# FE application tests: the equilibrium solver against exact answers, its tangent and Newton
# convergence, a coarse strength reduction, the executable (bad scenes, 1 against 2 MPI ranks).
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)
add_executable(test_fe_app
  test_main.cpp
  test_equilibrium.cpp
  test_strength_reduction.cpp
  test_chang_hicher_element.cpp
  test_fields.cpp
  test_erosion.cpp
  test_erosion_element.cpp
  test_trial_history.cpp
  test_threaded_assembly.cpp
)
target_link_libraries(test_fe_app suffusion_fe suffusion_point_driver GTest::gtest)
target_compile_definitions(test_fe_app PRIVATE
  SUFFUSION_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes"
  SUFFUSION_TEST_GOLD="${CMAKE_CURRENT_SOURCE_DIR}/gold"
  SUFFUSION_BINARY_DIR="${CMAKE_BINARY_DIR}")
deal_ii_setup_target(test_fe_app)
gtest_discover_tests(test_fe_app DISCOVERY_TIMEOUT 120)

# The executable as a user runs it, from a process without MPI of its own (an MPI process that
# starts mpirun would hand it its own MPI environment).
add_executable(test_fe_command_line test_command_line.cpp)
target_link_libraries(test_fe_command_line nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(test_fe_command_line PRIVATE
  SUFFUSION_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes"
  SUFFUSION_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(test_fe_command_line suffusion-fe)
gtest_discover_tests(test_fe_command_line DISCOVERY_TIMEOUT 60)

# The verdict table that `make run` prints (fe_app/scripts/verdict.py), on made-up summaries.
add_test(NAME fe_verdict_table
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/verdict_test.py ${PROJECT_SOURCE_DIR})
