# What every executable shares, with no dependency at all (the DEM and the FE application link it
# too): number reading and engineering notation, physical ranges for options and card keys, files
# written atomically, and the interruption handlers that keep them complete or absent.
add_library(suffusion_tools STATIC
  src/tools/number_text.cpp
  src/tools/physical_range.cpp
  src/tools/atomic_file.cpp
  src/tools/interruption.cpp
)
add_library(suffusion::tools ALIAS suffusion_tools)
target_include_directories(suffusion_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The erosion-aware Chang–Hicher law and the laws behind the MaterialLaw interface (linear
# elastic, Mohr–Coulomb), their cards and their registry: Eigen and nlohmann-json only, no deal.II.
add_library(suffusion_material
  src/voigt.cpp src/plane_rule.cpp src/card.cpp src/law.cpp src/law_registry.cpp
  src/linear_elastic.cpp src/mohr_coulomb.cpp)
# The Chang–Hicher law by concern: its packing and static hypothesis, contact elasticity, critical
# state, step equations, one implicit step, sub-stepping, and the law behind the interface.
foreach(part integrator contact_elasticity critical_state step_equations implicit_step substepping chang_hicher_law)
  target_sources(suffusion_material PRIVATE src/chang_hicher/${part}.cpp)
endforeach()
add_library(suffusion::material ALIAS suffusion_material)
target_include_directories(suffusion_material PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(suffusion_material PUBLIC Eigen3::Eigen suffusion::tools nlohmann_json::nlohmann_json)
target_compile_definitions(suffusion_material PUBLIC SUFFUSION_VERSION="${SUFFUSION_VERSION}")
# The per-plane loops of the integration are vectorised by the compiler only if a square root
# need not set errno and a division that a select avoids may be evaluated anyway. Neither
# changes a value: the law never reads errno or traps floating-point exceptions.
target_compile_options(suffusion_material PRIVATE -fno-math-errno -fno-trapping-math)

add_subdirectory(driver)
add_subdirectory(bench)
