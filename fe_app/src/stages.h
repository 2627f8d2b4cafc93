#pragma once
// The stages of a run as sequences of equilibrium solves: gravity loading, and the factor of
// safety by strength reduction. Each advances a parameter (the gravity factor, the strength
// reduction factor F) with automatic step control: the step grows after an easy solve, halves
// after a failed one, and the stage stops when it would fall below its minimum.

#include "equilibrium.h"
#include "trial_history.h"

#include <deal.II/base/conditional_ostream.h>

#include <array>
#include <cmath>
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
  double next_step = 0;  ///< the step a continuation from here would take
  unsigned int steps = 0, cutbacks = 0, iterations = 0;
  double smallest_step = HUGE_VAL;  ///< of the accepted steps
  std::string reason;    ///< why the last attempt failed, when not reached
};

/// Advances a parameter from `from` to `to`. `attempt(value, extrapolation)` solves one step to
/// `value` starting from `extrapolation` times the last accepted step's motion (the ratio of this
/// step to that one; 0 on the first step), accepts it if it converged and is acceptable, and
/// returns its outcome (converged = accepted). A value that failed is tried again from a closer
/// converged state: a failure from far away says nothing about a closer start (on a fine mesh
/// the step F = 1 → 1.25 fails where F = 1.25 holds). So only a failure at a step below
/// `minimum_step` stops the continuation, and the value it failed at bounds the parameter.
ContinuationResult continue_parameter(double from, double to, double first_step, double minimum_step,
                                      double maximum_step, unsigned int easy_iterations,
                                      const std::function<StepOutcome(double, double)> &attempt);

/// Gravity loading from zero in the scene's increments; then the displacements are reset.
/// Returns the monitor displacement under gravity (before the reset) when it converged, and sets
/// `smallest_step` (when given) to the smallest gravity step it took.
template <int dim>
std::optional<dealii::Tensor<1, dim>> apply_gravity(const Scene &scene, Equilibrium<dim> &equilibrium,
                                                     dealii::ConditionalOStream &log,
                                                     double *smallest_step = nullptr);

/// The smallest steps the run took to reach the state a strength reduction assesses. A rebuilt
/// trial may go as small as that, whatever its `Rebuilt trial halvings`: at F → 1 it must be
/// able to repeat the run, or the FoS just before an erosion stop would measure the trials' step
/// limit instead of the margin (the 3D bay's run needed 1/32 of its first erosion step at once).
struct SmallestSteps
{
  double gravity = HUGE_VAL;  ///< as a fraction of the self weight
  double erosion = HUGE_VAL;  ///< in t
};

struct StrengthReductionTrial
{
  double factor = 0;
  bool held = false;
  double reached = 0;          ///< highest F with equilibrium on the way to this trial
  double monitor_motion = 0;   ///< |Δu| at the monitor since the reference [m]
  unsigned int iterations = 0;
  std::string reason;
  bool failed_before = false;              ///< failed before at this F (TrialHistory): no solve
  std::optional<double> continued_from;   ///< went on from the trial at this F for this time
  /// A rebuilt trial through the erosion history: the time of its last converged step (none:
  /// it failed under gravity).
  std::optional<double> time_reached;
  /// A rebuilt trial whose stage failed where a trial at this larger F had got further, and so
  /// went on with finer steps (TrialHistory::furthest_above).
  std::optional<double> outlasted_by;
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

/// Bisection on F to the scene's tolerance, at the current (converged) state: the erosion state
/// at `time` of `field` (none: after gravity). Each trial either ramps F from the current state
/// or rebuilds the state with the reduced strengths (Strength reduction/Path). The states and
/// displacements are returned to where they were before. `gravity_motion` is the monitor's
/// displacement under gravity, the scale of the runaway criterion of ramped trials. The first
/// trial is 1 + `first_increment` (none: the scene's `First increment`). Rebuilt trials use and
/// extend `history` when given (the run's reductions at successive times share one): a failure
/// that a trial at a larger F outlasted goes on with finer steps, and with reused states a trial
/// goes on from the one at its F for an earlier time.
template <int dim>
StrengthReductionResult reduce_strength(const Scene &scene, Equilibrium<dim> &equilibrium, double gravity_motion,
                                        dealii::ConditionalOStream &log,
                                        const ErodedFractionField<dim> *field = nullptr, double time = 0,
                                        std::optional<double> first_increment = std::nullopt,
                                        TrialHistory<dim> *history = nullptr, const SmallestSteps &run_steps = {});
/// Whether the scene's strength reduction rebuilds each trial's state (the path "rebuilt", or
/// "auto" with a law that hardens to an asymptote).
template <int dim>
bool rebuilds_for_strength_reduction(const Scene &scene, const Equilibrium<dim> &equilibrium);
/// One accepted erosion step.
struct ErosionRecord
{
  double time = 0, fe_max = 0;
  std::array<double, 3> monitor{};  ///< the monitor's displacement since gravity loading [m]
  double step = 0;                  ///< in t, from the last accepted step
  unsigned int iterations = 0;
};

struct ErosionResult
{
  bool completed = false;  ///< the end time was reached
  /// No equilibrium at the minimum step while the monitor's displacement rate ran away.
  bool runaway = false;
  /// The monitor's displacement rate in the last converged step over that in the first.
  double rate_ratio = 0;
  std::string reason;           ///< why the erosion stopped before the end time
  double time = 0, fe_max = 0;  ///< the last converged step
  double failed_at = 0;         ///< the time of the last step that found no equilibrium
  std::vector<ErosionRecord> records;
};

/// Advances t from 0 to the end time, fe(x, t) from the field, with automatic step control.
/// `at_time(t)` is called when a strength-reduction time is reached (the steps land on them) and
/// `after_step(record)` after every accepted step.
template <int dim>
ErosionResult erode(const Scene &scene, Equilibrium<dim> &equilibrium, const ErodedFractionField<dim> &field,
                    dealii::ConditionalOStream &log, const std::function<void(const ErosionRecord &)> &after_step,
                    const std::function<void(double)> &at_time);
}  // namespace suffusion::fe
