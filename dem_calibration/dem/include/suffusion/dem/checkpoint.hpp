#pragma once
// Binary, versioned packing checkpoints with a checksum (FNV-1a 64 over all preceding bytes).
// The file holds everything a later run needs to continue bit-for-bit: particles, walls, contact
// law, integrator, touching contacts (normal and shear spring), time, step and reference state.
#include <string>

#include "suffusion/dem/scene.hpp"

namespace suffusion::dem {

constexpr unsigned checkpoint_version = 2;

// Writes to PATH.tmp then renames. Throws std::runtime_error on I/O failure.
void write_checkpoint(const Scene& scene, const std::string& path);
// Throws CheckpointError (a std::runtime_error) naming the file and the reason on a bad file.
Scene read_checkpoint(const std::string& path);

struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace suffusion::dem
