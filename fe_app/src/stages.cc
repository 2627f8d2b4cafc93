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

template <int dim>
std::optional<dealii::Tensor<1, dim>> apply_gravity(const Scene &scene, Equilibrium<dim> &equilibrium,
                                                     dealii::ConditionalOStream &log)
{
  const double first_step = 1.0 / scene.gravity.increments;
  const ContinuationResult result = continue_parameter(
    0.0, 1.0, first_step, scene.solver.minimum_step_fraction * first_step, 1.0, scene.solver.maximum_iterations / 4,
    [&](double factor, double extrapolation) {
      StepOutcome outcome = equilibrium.solve_step({factor, &equilibrium.materials()}, extrapolation);
      if (outcome.converged)
        equilibrium.accept_step();
      if (scene.output.verbose)
        print_residuals(log, outcome);
      log << "  gravity " << std::setw(6) << std::fixed << std::setprecision(3) << factor << ": "
          << (outcome.converged ? "converged" : "not converged (" + outcome.reason + ")") << " in "
          << outcome.iterations << " iterations" << std::endl;
      return outcome;
    });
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
StrengthReductionResult reduce_strength(const Scene &scene, Equilibrium<dim> &equilibrium,
                                        double gravity_motion, dealii::ConditionalOStream &log)
{
  const StrengthReductionParameters &parameters = scene.strength_reduction;
  StrengthReductionResult result;
  equilibrium.save();
  equilibrium.remember_reference();
  const dealii::Tensor<1, dim> reference_monitor = equilibrium.monitor_displacement();
  const double runaway = parameters.runaway_ratio * gravity_motion;
  double increment = parameters.first_increment;
  double next = 1 + increment;

  while (!result.upper || *result.upper - result.lower > 2 * parameters.tolerance)
  {
    StrengthReductionTrial trial;
    trial.factor = std::min(next, parameters.maximum_factor);
    // A trial ramps F from the largest value known to hold: the reference moves up with it.
    const ContinuationResult ramp = continue_parameter(
      result.lower, trial.factor, trial.factor - result.lower, 0.5 * parameters.tolerance, HUGE_VAL,
      scene.solver.maximum_iterations / 4, [&](double factor, double extrapolation) {
        const MaterialSet reduced = equilibrium.materials().with_strength_reduced(factor);
        StepOutcome outcome = equilibrium.solve_step({1.0, &reduced}, extrapolation);
        if (outcome.converged && gravity_motion > 0 &&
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
    trial.iterations = ramp.iterations;
    trial.reached = ramp.value;
    trial.monitor_motion = (equilibrium.monitor_displacement() - reference_monitor).norm();
    trial.held = ramp.reached;
    trial.reason = ramp.reason;
    if (ramp.reached)
    {
      result.lower = trial.factor;
      equilibrium.remember_reference();
      if (!result.upper)
      {
        if (trial.factor >= parameters.maximum_factor)
        {
          result.trials.push_back(trial);
          equilibrium.restore();
          return result;
        }
        increment *= 2;
        next = result.lower + increment;
      }
      else
        next = 0.5 * (result.lower + *result.upper);
    }
    else
    {
      // The ramp stopped where a step of less than the tolerance failed: that bounds F from above.
      result.upper = std::min(trial.factor, ramp.failed_at);
      result.mechanism = equilibrium.last_accepted_increment();
      // The way to the failed trial may have passed factors that hold: they raise the lower end.
      if (ramp.value > result.lower)
      {
        result.lower = ramp.value;
        equilibrium.remember_reference();
      }
      equilibrium.return_to_reference();
      next = 0.5 * (result.lower + *result.upper);
    }
    log << "  F = " << std::fixed << std::setprecision(4) << trial.factor << ": "
        << (trial.held ? "holds" : "fails (" + trial.reason + ")") << ", " << trial.iterations
        << " iterations; bracket [" << result.lower << ", "
        << (result.upper ? std::to_string(*result.upper) : std::string("-")) << "]" << std::endl;
    result.trials.push_back(trial);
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
  std::vector<double> targets = parameters.strength_reduction_times;
  std::sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
  if (targets.empty() || targets.back() < parameters.end_time)
    targets.push_back(parameters.end_time);

  const dealii::Tensor<1, dim> start_monitor = equilibrium.monitor_displacement();
  double first_rate = -1, latest_rate = 0, step = parameters.first_step;
  for (const double target : targets)
  {
    if (target > result.time)
    {
      const ContinuationResult segment = continue_parameter(
        result.time, target, step, parameters.minimum_step, parameters.maximum_step,
        scene.solver.maximum_iterations / 4, [&](double time, double extrapolation) {
          const auto [fe_max, admissible] = equilibrium.set_eroded_fraction(field, time);
          if (!admissible)
            throw SceneError(scene.file + ": Erosion/Eroded fraction: fe leaves [0, 1) at t = " + std::to_string(time));
          StepOutcome outcome = equilibrium.solve_step({1.0, &equilibrium.materials()}, extrapolation);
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
        result.failed = first_rate > 0 && latest_rate > parameters.runaway_rate_ratio * first_rate;
        result.reason = result.failed ? "no equilibrium at the minimum step, the monitor running away"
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

template std::optional<dealii::Tensor<1, 2>> apply_gravity(const Scene &, Equilibrium<2> &, dealii::ConditionalOStream &);
template std::optional<dealii::Tensor<1, 3>> apply_gravity(const Scene &, Equilibrium<3> &, dealii::ConditionalOStream &);
template StrengthReductionResult reduce_strength(const Scene &, Equilibrium<2> &, double, dealii::ConditionalOStream &);
template StrengthReductionResult reduce_strength(const Scene &, Equilibrium<3> &, double, dealii::ConditionalOStream &);
template ErosionResult erode(const Scene &, Equilibrium<2> &, const ErodedFractionField<2> &, dealii::ConditionalOStream &,
                             const std::function<void(const ErosionRecord &)> &, const std::function<void(double)> &);
template ErosionResult erode(const Scene &, Equilibrium<3> &, const ErodedFractionField<3> &, dealii::ConditionalOStream &,
                             const std::function<void(const ErosionRecord &)> &, const std::function<void(double)> &);
}  // namespace suffusion::fe

