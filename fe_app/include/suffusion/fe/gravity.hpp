#pragma once
// Gravity loading: the self weight applied in steps from zero, the first stage of every run and
// of every strength-reduction trial rebuilt from the initial state.

#include "suffusion/fe/step_control.hpp"

#include <deal.II/base/tensor.h>

#include <optional>

namespace suffusion::fe
{
/// Gravity from the fraction `from` of the self weight to all of it with `materials`, from a
/// first step down to a minimum one; each step logged when `log_steps`.
template <int dim>
ContinuationResult load_by_gravity(const Scene &scene, Equilibrium<dim> &equilibrium, const MaterialSet &materials,
                                   double from, double first_step, double minimum_step,
                                   dealii::ConditionalOStream &log, bool log_steps);

/// The run's gravity loading from zero in the scene's increments; then the displacements are
/// reset. Returns the monitor displacement under gravity (before the reset) when it converged,
/// and sets `smallest_step` (when given) to the smallest gravity step it took.
template <int dim>
std::optional<dealii::Tensor<1, dim>> apply_gravity(const Scene &scene, Equilibrium<dim> &equilibrium,
                                                     dealii::ConditionalOStream &log,
                                                     double *smallest_step = nullptr);
}  // namespace suffusion::fe
