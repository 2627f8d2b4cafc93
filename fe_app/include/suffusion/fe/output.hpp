#pragma once
// What a run leaves in its output folder: VTU/PVTU for ParaView, the mechanism (CSV and PNG),
// summary.json. Every file is written under a temporary name and renamed when complete, so that an
// interrupted run never leaves a file that looks complete.

#include "suffusion/fe/equilibrium.hpp"

#include "suffusion/tools/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace suffusion::fe
{
/// Writes `text` to `path` through `path.partial` (rank 0 only calls it, but for the .vtu pieces).
using suffusion::tools::write_file_atomically;

/// solution-NNNN.pvtu with one .vtu per rank: displacement, effective stress (tension positive, as
/// in continuum mechanics), p' and q (compression positive, as in soil mechanics), q/p', the
/// plastic measure, the void ratio, fe, u_w, the material id, the rank, every law's internal
/// variables by their names (cell averages; 0 in cells whose law has none of that name); and
/// `mechanism` when given.
/// Returns the .pvtu's name.
template <int dim>
std::string write_solution(Equilibrium<dim> &equilibrium, const std::string &directory, unsigned int counter,
                           const std::optional<dealii::TrilinosWrappers::MPI::Vector> &mechanism);

/// mechanism.csv (per cell vertex: cell, x, y, ux, uy of the motion) and, if `picture`,
/// mechanism.png drawn by fe_app/scripts/plot_mechanism.py with the system Python.
/// Returns false (with a warning on the log) when the picture could not be drawn.
template <int dim>
bool write_mechanism(const Equilibrium<dim> &equilibrium, const dealii::TrilinosWrappers::MPI::Vector &motion,
                     const std::string &directory, const std::string &title, bool picture);
/// stability.png from stability.csv in `directory` (FoS and crest settlement against erosion
/// progress), drawn by fe_app/scripts/plot_stability.py; false with a warning if it could not be.
bool draw_stability(const std::string &directory);
/// limit_paths.png from DIR/summary.json: λ(ω) of each factor of safety and t(ω) of the erosion,
/// when the run followed a continuation path.
bool draw_limit_paths(const std::string &directory);
}  // namespace suffusion::fe
