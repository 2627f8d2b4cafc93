#pragma once
// The factor of safety by strength reduction, the factor F (λ) dividing every strength. Two
// methods (Limit point/Method): the limit of λ along a work-controlled path from the current
// state (limit_path.hpp), or the bisection on trials, each reaching F by ramping it up from the
// current state or by rebuilding the state with the reduced strengths from the initial state
// through gravity and the erosion history (Strength reduction/Path).

#include "suffusion/fe/fields.hpp"
#include "suffusion/fe/limit_path.hpp"
#include "suffusion/fe/step_control.hpp"
#include "suffusion/fe/trial_history.hpp"

#include <deal.II/lac/trilinos_vector.h>

#include <optional>
#include <string>
#include <vector>

namespace suffusion::fe
{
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
  /// The continuation's path λ(ω), its verdict and its mechanism (none: bisection).
  std::optional<LimitPath> path;
  double lower = 1;             ///< the largest F with equilibrium
  std::optional<double> upper;  ///< the smallest F without (none: the slope holds at the maximum)
  double factor_of_safety() const
  {
    return path ? path->verdict.limit : upper ? 0.5 * (lower + *upper) : lower;
  }
  /// Whether the answer is a limit: the path's verdict, or a bracket closed by a failed trial.
  bool limit_reached() const { return path ? path->verdict.reached : upper.has_value(); }
  std::vector<StrengthReductionTrial> trials;
  /// The failure mechanism: the displacement increment of the last converged step on the way to
  /// the last failed trial (the velocity field just before collapse, as PLAXIS shows it).
  std::optional<dealii::TrilinosWrappers::MPI::Vector> mechanism;
};

/// What a strength reduction assesses and what the run's reductions share: one struct instead of
/// a long argument list.
template <int dim>
struct ReductionContext
{
  const Scene &scene;
  Equilibrium<dim> &equilibrium;
  dealii::ConditionalOStream &log;
  /// The monitor's displacement under gravity: the scale of a ramped trial's runaway.
  double gravity_motion = 0;
  /// The erosion whose history rebuilt trials replay (none: the run erodes nothing).
  const ErodedFractionField<dim> *field = nullptr;
  /// The trials of the run's reductions at earlier times (none: each reduction on its own): a
  /// failure that a trial at a larger F outlasted goes on with finer steps, and with reused
  /// states a trial goes on from the one at its F for an earlier time.
  TrialHistory<dim> *history = nullptr;
  /// The smallest steps the run has taken so far (none: no floor but the scene's).
  const SmallestSteps *run_steps = nullptr;
};

/// The factor of safety of the current (converged) state, the erosion state at `time` (0: after
/// gravity), by the scene's method. The states and displacements are returned to where they were
/// before. A bisection's first trial is 1 + `first_increment` (none: the scene's `First increment`).
template <int dim>
StrengthReductionResult reduce_strength(const ReductionContext<dim> &context, double time = 0,
                                        std::optional<double> first_increment = std::nullopt);

/// Whether the scene's strength reduction rebuilds each trial's state (the path "rebuilt", or
/// "auto" with a law that hardens to an asymptote).
template <int dim>
bool rebuilds_for_strength_reduction(const Scene &scene, const Equilibrium<dim> &equilibrium);
}  // namespace suffusion::fe
