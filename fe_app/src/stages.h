#pragma once
// The stages of a run as sequences of equilibrium solves: gravity loading, and the factor of
// safety by strength reduction. Each advances a parameter (the gravity factor, the strength
// reduction factor F) with automatic step control: the step grows after an easy solve, halves
// after a failed one, and the stage stops when it would fall below its minimum.

#include "equilibrium.h"

#include <deal.II/base/conditional_ostream.h>

#include <functional>
#include <optional>
#include <vector>

namespace suffusion::fe
{
/// How far a continuation got.
struct ContinuationResult
{
  bool reached = false;  ///< the target was reached
  double value = 0;      ///< the last converged value of the parameter
  double failed_at = 0;  ///< the value of the last failed attempt, when not reached
  unsigned int steps = 0, cutbacks = 0, iterations = 0;
  std::string reason;    ///< why the last attempt failed, when not reached
};

/// Advances a parameter from `from` to `to`. `attempt(value, extrapolation)` solves one step to
/// `value` starting from `extrapolation` times the last accepted step's motion (the ratio of this
/// step to that one; 0 on the first step), accepts it if it converged and is acceptable, and
/// returns its outcome (converged = accepted).
ContinuationResult continue_parameter(double from, double to, double first_step, double minimum_step,
                                      unsigned int easy_iterations,
                                      const std::function<StepOutcome(double, double)> &attempt);

/// Gravity loading from zero in the scene's increments; then the displacements are reset.
/// Returns the monitor displacement under gravity (before the reset) when it converged.
template <int dim>
std::optional<dealii::Tensor<1, dim>> apply_gravity(const Scene &scene, Equilibrium<dim> &equilibrium,
                                                     dealii::ConditionalOStream &log);

struct StrengthReductionTrial
{
  double factor = 0;
  bool held = false;
  double reached = 0;          ///< highest F with equilibrium on the way to this trial
  double monitor_motion = 0;   ///< |Δu| at the monitor since the reference [m]
  unsigned int iterations = 0;
  std::string reason;
};

struct StrengthReductionResult
{
  double lower = 1;             ///< the largest F with equilibrium
  std::optional<double> upper;  ///< the smallest F without (none: the slope holds at the maximum)
  double factor_of_safety() const { return upper ? 0.5 * (lower + *upper) : lower; }
  std::vector<StrengthReductionTrial> trials;
  /// The failure mechanism: the displacement increment of the last converged step on the way to
  /// the last failed trial (the velocity field just before collapse, as PLAXIS shows it).
  std::optional<dealii::TrilinosWrappers::MPI::Vector> mechanism;
};

/// Bisection on F from the current (converged) state, to the scene's tolerance. The states are
/// returned to where they were before. `gravity_motion` is the monitor's displacement under gravity,
/// the scale of the runaway criterion.
template <int dim>
StrengthReductionResult reduce_strength(const Scene &scene, Equilibrium<dim> &equilibrium,
                                        double gravity_motion, dealii::ConditionalOStream &log);
}  // namespace suffusion::fe
