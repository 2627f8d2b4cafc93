#pragma once
// Particle snapshots as VTK unstructured grids (.vtu, ASCII): points with radius, velocity, m^p, id.
#include <string>

#include "suffusion/dem/scene.hpp"

namespace suffusion::dem {

// Writes PATH (through PATH.tmp and a rename). m^p needs the forces of the current configuration.
void write_vtu(const Scene& scene, const std::string& path);

}  // namespace suffusion::dem
