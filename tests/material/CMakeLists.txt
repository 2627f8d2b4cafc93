# Material tests: the laws, their integration and interface, the driver, the cards and the
# checks and output files every executable shares.
add_executable(test_material
  test_plane_rule.cpp
  test_chang_hicher.cpp
  test_integration.cpp
  test_driver.cpp
  test_card.cpp
  test_law_registry.cpp
  test_hertz_mindlin.cpp
  test_mohr_coulomb.cpp
  test_material_laws.cpp
  test_tools.cpp
)
find_package(Threads REQUIRED)
target_link_libraries(test_material PRIVATE suffusion_point_driver nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main Threads::Threads)
target_compile_definitions(test_material PRIVATE
  SUFFUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SUFFUSION_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(test_material DISCOVERY_TIMEOUT 60)

# The card tables of material/README.md are the registry's own (suffusion-point --print-card-keys).
add_test(NAME material_card_tables_are_current
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_card_tables.py
                 ${CMAKE_BINARY_DIR}/bin/suffusion-point ${PROJECT_SOURCE_DIR}/material/README.md)
