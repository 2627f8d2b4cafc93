#pragma once
// Step 1 of the protocol: random non-overlapping spheres in a cubic box of fixed walls.
#include <cstdint>

#include "suffusion/dem/grading.hpp"
#include "suffusion/dem/scene.hpp"

namespace suffusion::dem {

struct GenerationParameters {
  std::size_t count = 1000;
  Grading grading = Grading::uniform_diameter(0.5e-3, 1.5e-3);
  double solid_fraction = 0.3;  // of the initial cloud (radius expansion follows)
  std::uint64_t seed = 1;
  double density = 2600.0;
};

// Same parameters and seed, same packing. Throws std::runtime_error if a sphere cannot be placed.
Scene generate(const GenerationParameters& parameters);

}  // namespace suffusion::dem
