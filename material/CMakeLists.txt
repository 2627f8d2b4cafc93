# The erosion-aware Chang–Hicher law: Eigen only, no deal.II.
add_library(suffusion_material INTERFACE)
add_library(suffusion::material ALIAS suffusion_material)
