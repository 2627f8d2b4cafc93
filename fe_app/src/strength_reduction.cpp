#include "suffusion/fe/strength_reduction.hpp"

#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/gravity.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace suffusion::fe
{
namespace
{
/// A trial F reached by ramping F up from the largest value known to hold (the reference); the
/// reference moves up with every converged step. Each step fails when the monitor runs away.
template <int dim>
ContinuationResult ramp_strength_reduction(const Scene &scene, Equilibrium<dim> &equilibrium, double from, double to,
                                           const dealii::Tensor<1, dim> &reference_monitor, double runaway,
                                           dealii::ConditionalOStream &log)
{
  return continue_parameter(
    from, to, to - from, 0.5 * scene.strength_reduction.tolerance, HUGE_VAL, scene.solver.maximum_iterations / 4,
    [&](double factor, double extrapolation) {
      const MaterialSet reduced = equilibrium.materials().with_strength_reduced(factor);
      StepOutcome outcome = equilibrium.solve_step({1.0, &reduced}, extrapolation);
      if (outcome.converged && runaway > 0 &&
          (equilibrium.monitor_displacement(true) - reference_monitor).norm() > runaway)
      {
        outcome.converged = false;
        outcome.reason = "runaway displacement at the monitor";
      }
      if (outcome.converged)
        equilibrium.accept_step();
      if (scene.output.verbose)
      {
        log << "    F " << std::fixed << std::setprecision(5) << factor << (outcome.converged ? " converged" : " failed");
        print_residuals(log, outcome);
      }
      return outcome;
    });
}

/// "t = 0.0500", as the log writes a time.
std::string time_text(double time)
{
  std::ostringstream text;
  text << "t = " << std::fixed << std::setprecision(4) << time;
  return text.str();
}

template <int dim>
struct RebuiltTrial
{
  ContinuationResult continuation;
  dealii::Tensor<1, dim> monitor;                 ///< at the last converged step
  typename Equilibrium<dim>::Vector mechanism;    ///< the last converged increment
  bool failed_before = false;                      ///< it failed before: no solve this time
  std::optional<double> continued_from;           ///< the time of the earlier trial it went on from
  std::optional<double> time_reached;             ///< of its last converged step (none: gravity failed)
  std::optional<double> outlasted_by;             ///< the larger F that got further (finer steps taken)
};

/// A trial F reached by rebuilding the state with the reduced strengths: from the initial
/// state, gravity loading and then the erosion history up to `time`. It holds when every stage
/// finds equilibrium (down to its minimum step). With a history, a trial at F for an earlier time
/// is gone on from (it held) or repeated (it failed), and this one is kept for the next. A stage
/// that fails where a trial at a larger F got further goes on with steps a quarter as small:
/// a weaker dike cannot hold where a stronger one does not, so such a failure is Newton's reach
/// near the limit (round-off, a step sequence) deciding, and finer steps take that reach back.
template <int dim>
RebuiltTrial<dim> rebuild_with_reduced_strength(const ReductionContext<dim> &context, double factor, double time)
{
  const Scene &scene = context.scene;
  Equilibrium<dim> &equilibrium = context.equilibrium;
  dealii::ConditionalOStream &log = context.log;
  const ErodedFractionField<dim> *field = context.field;
  TrialHistory<dim> *history = context.history;
  const SmallestSteps run_steps = context.run_steps ? *context.run_steps : SmallestSteps{};
  const MaterialSet reduced = equilibrium.materials().with_strength_reduced(factor);
  const ErosionParameters &erosion = scene.erosion;
  // The trial's steps may halve `Rebuilt trial halvings` times below the first, or further down
  // to the smallest the run itself took (never below the run's own minimum).
  const double halved = std::ldexp(1.0, -static_cast<int>(scene.strength_reduction.rebuilt_trial_halvings));
  const double gravity_first_step = 1.0 / scene.gravity.increments;
  const double minimum_gravity_step = std::max(std::min(halved * gravity_first_step, run_steps.gravity),
                                               scene.solver.minimum_step_fraction * gravity_first_step);
  double minimum_erosion_step =
    std::max(std::min(halved * erosion.first_step, run_steps.erosion), erosion.minimum_step);
  const bool erodes = field != nullptr && time > 0;
  RebuiltTrial<dim> trial;
  ContinuationResult &result = trial.continuation;
  result.failed_at = factor;
  constexpr double finer = 0.25;
  // A stage that stopped at `progress` (−1: under gravity) where a trial at a larger F got further
  // goes on from where it stopped, `continuation(from, first step, minimum step)`, with steps a
  // quarter as small as `minimum` (never below the run's floor), which then stays its minimum.
  const auto go_on_finer = [&](ContinuationResult &stage, double progress, double &minimum, double floor,
                               const auto &continuation) {
    if (stage.reached || !history || !(minimum > floor * (1 + 1e-12)))
      return;
    const std::optional<double> outlasting = history->outlasting(factor, progress, minimum);
    if (!outlasting)
      return;
    trial.outlasted_by = outlasting;
    minimum = std::max(finer * minimum, floor);
    stage = joined(stage, continuation(stage.value, std::max(stage.next_step, minimum), minimum));
  };

  const typename TrialHistory<dim>::Record *known =
    history ? history->usable(factor, time, minimum_gravity_step, minimum_erosion_step) : nullptr;
  if (known && !known->held)
  {
    trial.failed_before = true;
    result.reason = known->reason + ": failed " +
                    (known->time > 0 ? "on the way to " + time_text(known->time) : std::string("before erosion")) +
                    " already";
    trial.monitor = known->monitor;
    trial.time_reached = known->time_reached;
    trial.mechanism = known->mechanism;
    return trial;
  }
  double minimum_gravity_step_taken = minimum_gravity_step;
  double reached = 0, step = erosion.first_step;
  if (known)
  {
    equilibrium.resume_from(*known->state);
    reached = known->time;
    step = known->next_step;
    trial.continued_from = known->time;
  }
  else
  {
    equilibrium.return_to_initial_state(reduced);
    result = load_by_gravity(scene, equilibrium, reduced, 0.0, gravity_first_step, minimum_gravity_step, log,
                             scene.output.verbose);
    go_on_finer(result, -1.0, minimum_gravity_step_taken, scene.solver.minimum_step_fraction * gravity_first_step,
                [&](double from, double first_step, double minimum_step) {
                  return load_by_gravity(scene, equilibrium, reduced, from, first_step, minimum_step, log,
                                         scene.output.verbose);
                });
    result.failed_at = factor;
  }
  bool held = known != nullptr || result.reached;
  const bool through_gravity = held;
  if (held && erodes)
  {
    const ErosionProgress progress = replay_erosion<dim>(
      {scene, equilibrium, reduced, *field}, reached, time, step, minimum_erosion_step,
      [&](double t, const StepOutcome &outcome, double) {
        if (scene.output.verbose)
          log << "    F " << std::fixed << std::setprecision(5) << factor << ", t " << std::scientific
              << std::setprecision(4) << t << (outcome.converged ? " converged" : " failed") << std::endl;
      },
      [&](ContinuationResult &segment, const ErosionSegment &go_on) {
        go_on_finer(segment, segment.value, minimum_erosion_step, erosion.minimum_step, go_on);
      });
    result.iterations += progress.iterations;
    result.steps += progress.steps;
    result.cutbacks += progress.cutbacks;
    step = progress.next_step;
    reached = progress.time;
    if (!progress.reached)
    {
      held = false;
      result.reason = progress.failed_segment.reason;
    }
  }
  if (through_gravity)
    trial.time_reached = reached;
  result.reached = held;
  result.value = held ? factor : 0.0;
  trial.monitor = equilibrium.monitor_displacement();
  trial.mechanism = equilibrium.last_accepted_increment();
  if (history)
  {
    typename TrialHistory<dim>::Record record;
    record.factor = factor;
    record.time = time;
    record.held = held;
    record.next_step = step;
    record.minimum_gravity_step = minimum_gravity_step_taken;
    record.minimum_erosion_step = minimum_erosion_step;
    record.reason = result.reason;
    record.monitor = trial.monitor;
    record.time_reached = trial.time_reached;
    if (!held)
      record.mechanism = trial.mechanism;
    else if (history->keeps_states())
      record.state = equilibrium.take_snapshot();
    history->store(std::move(record));
  }
  return trial;
}

/// The limit of λ along a work-controlled path from the current state: the laws relax a state
/// reached at a higher strength to their reduced one (every law must).
template <int dim>
StrengthReductionResult reduce_strength_along_path(const ReductionContext<dim> &context)
{
  const Scene &scene = context.scene;
  Equilibrium<dim> &equilibrium = context.equilibrium;
  const LimitPointParameters &limit = scene.limit_point;
  const MaterialSet &materials = equilibrium.materials();
  MaterialSet reduced = materials;
  const auto request_at = [&](double factor) {
    reduced = materials.with_strength_reduced(factor);
    return StepRequest{1.0, &reduced};
  };
  LimitPathControls controls = limit_path_controls(scene);
  controls.first_parameter_step = limit.first_step;
  controls.parameter_tolerance = limit.factor_tolerance;
  controls.maximum_parameter = scene.strength_reduction.maximum_factor;
  controls.minimum_parameter = 0.01;
  StrengthReductionResult result;
  equilibrium.save();
  result.path = follow_to_limit<dim>(
    equilibrium, request_at, 1.0, controls, std::nullopt, [&](const PathPoint &point, const StepOutcome &outcome) {
      if (!outcome.converged)
        context.log << "  " << (point.controlled ? "omega = " : "lambda = ") << std::scientific << std::setprecision(4)
                    << (point.controlled ? point.work : point.parameter) << ": not converged (" << outcome.reason
                    << "), step halved" << std::endl;
      else
        context.log << "  lambda = " << std::fixed << std::setprecision(4) << point.parameter << ", omega = "
                    << std::scientific << std::setprecision(4) << point.work << ", " << outcome.iterations
                    << " iterations" << (point.controlled ? "" : " (lambda prescribed)") << std::endl;
      if (scene.output.verbose)
        print_residuals(context.log, outcome);
    });
  result.mechanism = result.path->mechanism;
  equilibrium.restore();
  return result;
}
}  // namespace

template <int dim>
bool rebuilds_for_strength_reduction(const Scene &scene, const Equilibrium<dim> &equilibrium)
{
  if (scene.limit_point.method == StabilityMethod::continuation)
    return false;
  const ReductionPath path = scene.strength_reduction.path;
  return path == ReductionPath::rebuilt ||
         (path == ReductionPath::automatic && equilibrium.materials().any_hardens_to_asymptote());
}

template <int dim>
StrengthReductionResult reduce_strength(const ReductionContext<dim> &context, double time,
                                        std::optional<double> first_increment)
{
  if (context.scene.limit_point.method == StabilityMethod::continuation)
    return reduce_strength_along_path(context);
  const Scene &scene = context.scene;
  Equilibrium<dim> &equilibrium = context.equilibrium;
  dealii::ConditionalOStream &log = context.log;
  const double gravity_motion = context.gravity_motion;
  const StrengthReductionParameters &parameters = scene.strength_reduction;
  const bool rebuild = rebuilds_for_strength_reduction(scene, equilibrium);
  const bool eroded = context.field != nullptr && time > 0;  // rebuilt trials replay an erosion history
  StrengthReductionResult result;
  equilibrium.save();
  equilibrium.remember_reference();
  const dealii::Tensor<1, dim> reference_monitor = equilibrium.monitor_displacement();
  const double runaway = gravity_motion > 0 ? parameters.runaway_ratio * gravity_motion : 0.0;
  double increment = first_increment.value_or(parameters.first_increment);
  double next = 1 + increment;

  // A bracket as wide as twice the tolerance is narrow enough: the margin is for its round-off
  // (1.1 − 1.0 exceeds 0.1 in binary).
  while (!result.upper || *result.upper - result.lower > 2 * parameters.tolerance * (1 + 1e-12))
  {
    StrengthReductionTrial trial;
    trial.factor = std::min(next, parameters.maximum_factor);
    std::optional<RebuiltTrial<dim>> rebuilt;
    if (rebuild)
      rebuilt = rebuild_with_reduced_strength(context, trial.factor, time);
    const ContinuationResult ramp =
      rebuild ? rebuilt->continuation
              : ramp_strength_reduction(scene, equilibrium, result.lower, trial.factor, reference_monitor, runaway, log);
    trial.iterations = ramp.iterations;
    trial.reached = std::max(ramp.value, result.lower);
    trial.monitor_motion =
      ((rebuild ? rebuilt->monitor : equilibrium.monitor_displacement()) - reference_monitor).norm();
    trial.held = ramp.reached;
    trial.reason = ramp.reason;
    if (rebuild)
    {
      trial.failed_before = rebuilt->failed_before;
      trial.continued_from = rebuilt->continued_from;
      trial.outlasted_by = rebuilt->outlasted_by;
      if (eroded)
        trial.time_reached = rebuilt->time_reached;
    }
    bool held_at_maximum = false;
    if (ramp.reached)
    {
      result.lower = trial.factor;
      equilibrium.remember_reference();
      held_at_maximum = !result.upper && trial.factor >= parameters.maximum_factor;
      if (!result.upper)
      {
        increment *= 2;
        next = result.lower + increment;
      }
      else
        next = 0.5 * (result.lower + *result.upper);
    }
    else
    {
      // The trial stopped where a step of less than the tolerance failed: that bounds F from above.
      result.upper = std::min(trial.factor, ramp.failed_at);
      result.mechanism = rebuild ? rebuilt->mechanism : equilibrium.last_accepted_increment();
      // The way to the failed trial may have passed factors that hold: they raise the lower end.
      if (ramp.value > result.lower)
      {
        result.lower = ramp.value;
        equilibrium.remember_reference();
      }
      equilibrium.return_to_reference();
      next = 0.5 * (result.lower + *result.upper);
    }
    // Where a trial through the erosion history stopped: a trial that fails early measures the
    // start of erosion, not the state it was asked about.
    std::string where;
    if (!trial.held && eroded)
      where = trial.time_reached ? " past " + time_text(*trial.time_reached) : std::string(" under gravity");
    log << "  F = " << std::fixed << std::setprecision(4) << trial.factor << ": "
        << (trial.held ? "holds" : "fails" + where + " (" + trial.reason + ")") << ", " << trial.iterations
        << " iterations";
    if (trial.continued_from)
      log << ", going on from its state "
          << (*trial.continued_from > 0 ? "at " + time_text(*trial.continued_from) : std::string("before erosion"));
    if (trial.outlasted_by)
      log << ", with steps a quarter as small after F = " << std::fixed << std::setprecision(4) << *trial.outlasted_by
          << " got further";
    log << "; bracket [" << result.lower << ", "
        << (result.upper ? std::to_string(*result.upper) : std::string("-")) << "]" << std::endl;
    result.trials.push_back(trial);
    if (held_at_maximum)
      break;  // the slope holds at the largest factor asked about
  }
  equilibrium.restore();
  return result;
}

template bool rebuilds_for_strength_reduction(const Scene &, const Equilibrium<2> &);
template bool rebuilds_for_strength_reduction(const Scene &, const Equilibrium<3> &);
template StrengthReductionResult reduce_strength(const ReductionContext<2> &, double, std::optional<double>);
template StrengthReductionResult reduce_strength(const ReductionContext<3> &, double, std::optional<double>);
}  // namespace suffusion::fe
