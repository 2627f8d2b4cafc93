#include "stages.h"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace suffusion::fe
{
namespace
{
/// The relative residual norms of one step's Newton iterations (Output/Verbose).
void print_residuals(dealii::ConditionalOStream &log, const StepOutcome &outcome)
{
  log << "    residuals";
  for (const double residual : outcome.residuals)
    log << ' ' << std::scientific << std::setprecision(2) << residual;
  log << std::endl;
}
}  // namespace

ContinuationResult continue_parameter(double from, double to, double first_step, double minimum_step,
                                      double maximum_step, unsigned int easy_iterations,
                                      const std::function<StepOutcome(double, double)> &attempt)
{
  ContinuationResult result;
  result.value = from;
  double step = std::min(first_step, to - from);
  double last_step = 0;
  while (result.value < to)
  {
    if (step < minimum_step)
    {
      result.next_step = step;
      return result;
    }
    // The last step lands exactly on the target, and no step leaves a sliver behind it.
    double next = result.value + step;
    if (next > to - 0.01 * step)
      next = to;
    const StepOutcome outcome = attempt(next, last_step > 0 ? (next - result.value) / last_step : 0.0);
    result.iterations += outcome.iterations;
    if (outcome.converged)
    {
      ++result.steps;
      step = next - result.value;
      result.smallest_step = std::min(result.smallest_step, step);
      last_step = step;
      result.value = next;
      if (outcome.iterations <= easy_iterations)
        step = std::min(2 * step, maximum_step);
      continue;
    }
    ++result.cutbacks;
    result.reason = outcome.reason;
    result.failed_at = next;
    step = 0.5 * (next - result.value);
  }
  result.reached = true;
  result.next_step = step;
  return result;
}

namespace
{
/// Gravity from the fraction `from` of the self weight to all of it with `materials`, from a
/// first step down to a minimum one; each step logged when `log_steps`.
template <int dim>
ContinuationResult load_by_gravity(const Scene &scene, Equilibrium<dim> &equilibrium, const MaterialSet &materials,
                                   double from, double first_step, double minimum_step,
                                   dealii::ConditionalOStream &log, bool log_steps)
{
  return continue_parameter(
    from, 1.0, first_step, minimum_step, 1.0, scene.solver.maximum_iterations / 4,
    [&](double factor, double extrapolation) {
      StepOutcome outcome = equilibrium.solve_step({factor, &materials}, extrapolation);
      if (outcome.converged)
        equilibrium.accept_step();
      if (log_steps)
      {
        if (scene.output.verbose)
          print_residuals(log, outcome);
        log << "  gravity " << std::setw(6) << std::fixed << std::setprecision(3) << factor << ": "
            << (outcome.converged ? "converged" : "not converged (" + outcome.reason + ")") << " in "
            << outcome.iterations << " iterations" << std::endl;
      }
      return outcome;
    });
}

/// One erosion step to time t with `materials`: fe from the field at t, then a Newton solve
/// (the caller accepts it). Returns the outcome and the largest fe in the mesh.
template <int dim>
std::pair<StepOutcome, double> erosion_step(const Scene &scene, Equilibrium<dim> &equilibrium,
                                            const MaterialSet &materials, const ErodedFractionField<dim> &field,
                                            double time, double extrapolation)
{
  const auto [fe_max, admissible] = equilibrium.set_eroded_fraction(field, time);
  if (!admissible)
    throw SceneError(scene.file + ": Erosion/Eroded fraction: fe leaves [0, 1) at t = " + std::to_string(time));
  return {equilibrium.solve_step({1.0, &materials}, extrapolation), fe_max};
}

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

/// The times an erosion history up to `end` lands on: the strength-reduction times before it,
/// then `end`. The run's erosion and every rebuilt trial take the same ones, so that a trial for a
/// later time begins, step for step, with the trial for an earlier one.
std::vector<double> landing_times(const ErosionParameters &parameters, double end)
{
  std::vector<double> times;
  for (const double time : parameters.strength_reduction_times)
    if (time < end)
      times.push_back(time);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  times.push_back(end);
  return times;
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

/// Two continuations of one stage, the second going on where the first stopped (with the
/// first's reason where the second had none to give: it stopped before trying a step).
ContinuationResult joined(const ContinuationResult &first, ContinuationResult second)
{
  if (second.reason.empty())
    second.reason = first.reason;
  second.iterations += first.iterations;
  second.steps += first.steps;
  second.cutbacks += first.cutbacks;
  second.smallest_step = std::min(first.smallest_step, second.smallest_step);
  return second;
}

/// A trial F reached by rebuilding the state with the reduced strengths: from the initial
/// state, gravity loading and then the erosion history up to `time`. It holds when every stage
/// finds equilibrium (down to its minimum step). With a history, a trial at F for an earlier time
/// is gone on from (it held) or repeated (it failed), and this one is kept for the next. A stage
/// that fails where a trial at a larger F got further goes on with steps a quarter as small:
/// a weaker dike cannot hold where a stronger one does not, so such a failure is Newton's reach
/// near the limit (round-off, a step sequence) deciding, and finer steps take that reach back.
template <int dim>
RebuiltTrial<dim> rebuild_with_reduced_strength(const Scene &scene, Equilibrium<dim> &equilibrium, double factor,
                                                const ErodedFractionField<dim> *field, double time,
                                                TrialHistory<dim> *history, const SmallestSteps &run_steps,
                                                dealii::ConditionalOStream &log)
{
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
    for (const double target : landing_times(erosion, time))
    {
      if (target <= reached)
        continue;
      const auto erode_to = [&](double from, double first_step, double minimum_step) {
        return continue_parameter(
          from, target, first_step, minimum_step, erosion.maximum_step, scene.solver.maximum_iterations / 4,
          [&](double t, double extrapolation) {
            const StepOutcome outcome = erosion_step(scene, equilibrium, reduced, *field, t, extrapolation).first;
            if (outcome.converged)
              equilibrium.accept_step();
            if (scene.output.verbose)
              log << "    F " << std::fixed << std::setprecision(5) << factor << ", t " << std::scientific
                  << std::setprecision(4) << t << (outcome.converged ? " converged" : " failed") << std::endl;
            return outcome;
          });
      };
      ContinuationResult segment = erode_to(reached, step, minimum_erosion_step);
      go_on_finer(segment, segment.value, minimum_erosion_step, erosion.minimum_step, erode_to);
      result.iterations += segment.iterations;
      result.steps += segment.steps;
      result.cutbacks += segment.cutbacks;
      step = segment.next_step;
      if (!segment.reached)
      {
        held = false;
        result.reason = segment.reason;
        reached = segment.value;
        break;
      }
      reached = target;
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
}  // namespace

template <int dim>
std::optional<dealii::Tensor<1, dim>> apply_gravity(const Scene &scene, Equilibrium<dim> &equilibrium,
                                                     dealii::ConditionalOStream &log, double *smallest_step)
{
  const double first_step = 1.0 / scene.gravity.increments;
  const ContinuationResult result = load_by_gravity(scene, equilibrium, equilibrium.materials(), 0.0, first_step,
                                                    scene.solver.minimum_step_fraction * first_step, log, true);
  if (smallest_step)
    *smallest_step = result.smallest_step;
  if (!result.reached)
  {
    log << "Gravity: no equilibrium beyond " << result.value << " of the self weight" << std::endl;
    return std::nullopt;
  }
  const dealii::Tensor<1, dim> motion = equilibrium.monitor_displacement();
  log << "Gravity: equilibrium in " << result.steps << " steps, " << result.iterations
      << " Newton iterations; monitor displacement " << std::scientific << std::setprecision(3)
      << motion << " m" << std::endl;
  equilibrium.reset_displacement();
  return motion;
}

template <int dim>
bool rebuilds_for_strength_reduction(const Scene &scene, const Equilibrium<dim> &equilibrium)
{
  const std::string &path = scene.strength_reduction.path;
  return path == "rebuilt" || (path == "auto" && equilibrium.materials().any_hardens_to_asymptote());
}

template <int dim>
StrengthReductionResult reduce_strength(const Scene &scene, Equilibrium<dim> &equilibrium, double gravity_motion,
                                        dealii::ConditionalOStream &log, const ErodedFractionField<dim> *field,
                                        double time, std::optional<double> first_increment,
                                        TrialHistory<dim> *history, const SmallestSteps &run_steps)
{
  const StrengthReductionParameters &parameters = scene.strength_reduction;
  const bool rebuild = rebuilds_for_strength_reduction(scene, equilibrium);
  const bool eroded = field != nullptr && time > 0;  // rebuilt trials replay an erosion history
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
      rebuilt = rebuild_with_reduced_strength(scene, equilibrium, trial.factor, field, time, history, run_steps, log);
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

template <int dim>
ErosionResult erode(const Scene &scene, Equilibrium<dim> &equilibrium, const ErodedFractionField<dim> &field,
                    dealii::ConditionalOStream &log, const std::function<void(const ErosionRecord &)> &after_step,
                    const std::function<void(double)> &at_time)
{
  const ErosionParameters &parameters = scene.erosion;
  ErosionResult result;
  // The steps land on every strength-reduction time, then on the end time.
  const std::vector<double> targets = landing_times(parameters, parameters.end_time);

  const dealii::Tensor<1, dim> start_monitor = equilibrium.monitor_displacement();
  double first_rate = -1, latest_rate = 0, step = parameters.first_step;
  for (const double target : targets)
  {
    if (target > result.time)
    {
      const ContinuationResult segment = continue_parameter(
        result.time, target, step, parameters.minimum_step, parameters.maximum_step,
        scene.solver.maximum_iterations / 4, [&](double time, double extrapolation) {
          const auto [outcome, fe_max] =
            erosion_step(scene, equilibrium, equilibrium.materials(), field, time, extrapolation);
          if (scene.output.verbose)
            print_residuals(log, outcome);
          if (!outcome.converged)
          {
            log << "  t = " << std::scientific << std::setprecision(4) << time << ": not converged ("
                << outcome.reason << "), step cut back" << std::endl;
            return outcome;
          }
          const double dt = time - result.time;
          const double before = (equilibrium.monitor_displacement() - start_monitor).norm();
          equilibrium.accept_step();
          const dealii::Tensor<1, dim> monitor = equilibrium.monitor_displacement() - start_monitor;
          latest_rate = std::abs(monitor.norm() - before) / dt;
          if (first_rate < 0)
            first_rate = latest_rate;
          result.time = time;
          result.fe_max = fe_max;
          ErosionRecord record;
          record.time = time;
          record.fe_max = fe_max;
          record.step = dt;
          for (unsigned int d = 0; d < dim; ++d)
            record.monitor[d] = monitor[d];
          record.iterations = outcome.iterations;
          result.records.push_back(record);
          log << "  t = " << std::scientific << std::setprecision(4) << time << ": fe max " << std::fixed
              << std::setprecision(4) << fe_max << ", monitor " << std::scientific << std::setprecision(3) << monitor
              << " m, " << outcome.iterations << " iterations" << std::endl;
          after_step(record);
          return outcome;
        });
      step = segment.next_step;
      if (!segment.reached)
      {
        result.failed_at = segment.failed_at;
        // A limit point: the displacement per unit time grows without bound as it is approached.
        result.rate_ratio = first_rate > 0 ? latest_rate / first_rate : 0.0;
        result.runaway = first_rate > 0 && latest_rate > parameters.runaway_rate_ratio * first_rate;
        result.reason = result.runaway ? "no equilibrium at the minimum step, the monitor running away"
                                       : "no equilibrium at the minimum step without runaway (" + segment.reason + ")";
        return result;
      }
    }
    if (std::find(parameters.strength_reduction_times.begin(), parameters.strength_reduction_times.end(), target) !=
        parameters.strength_reduction_times.end())
      at_time(target);
  }
  result.completed = true;
  return result;
}

template std::optional<dealii::Tensor<1, 2>> apply_gravity(const Scene &, Equilibrium<2> &, dealii::ConditionalOStream &,
                                                           double *);
template std::optional<dealii::Tensor<1, 3>> apply_gravity(const Scene &, Equilibrium<3> &, dealii::ConditionalOStream &,
                                                           double *);
template StrengthReductionResult reduce_strength(const Scene &, Equilibrium<2> &, double, dealii::ConditionalOStream &,
                                                 const ErodedFractionField<2> *, double, std::optional<double>,
                                                 TrialHistory<2> *, const SmallestSteps &);
template StrengthReductionResult reduce_strength(const Scene &, Equilibrium<3> &, double, dealii::ConditionalOStream &,
                                                 const ErodedFractionField<3> *, double, std::optional<double>,
                                                 TrialHistory<3> *, const SmallestSteps &);
template bool rebuilds_for_strength_reduction(const Scene &, const Equilibrium<2> &);
template bool rebuilds_for_strength_reduction(const Scene &, const Equilibrium<3> &);
template ErosionResult erode(const Scene &, Equilibrium<2> &, const ErodedFractionField<2> &, dealii::ConditionalOStream &,
                             const std::function<void(const ErosionRecord &)> &, const std::function<void(double)> &);
template ErosionResult erode(const Scene &, Equilibrium<3> &, const ErodedFractionField<3> &, dealii::ConditionalOStream &,
                             const std::function<void(const ErosionRecord &)> &, const std::function<void(double)> &);
}  // namespace suffusion::fe

