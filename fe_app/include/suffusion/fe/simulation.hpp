#pragma once
// One run of a scene from top to bottom: mesh, materials, equilibrium, the stages, the outputs.

#include "suffusion/fe/scene.hpp"

#include <deal.II/base/mpi.h>

#include <nlohmann/json.hpp>

#include <string>

namespace suffusion::fe
{
/// Runs the scene and writes its outputs into `output_directory` (created if missing); returns
/// the summary that was written as summary.json. Throws SceneError for a bad scene (before any
/// output is written) and std::exception for anything else. Collective over `communicator`.
nlohmann::json run_scene(const Scene &scene, const std::string &output_directory, MPI_Comm communicator);
}  // namespace suffusion::fe
