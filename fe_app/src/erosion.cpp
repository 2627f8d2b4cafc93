#include "suffusion/fe/erosion.hpp"

#include <algorithm>
#include <iomanip>

namespace suffusion::fe
{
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
ErosionProgress replay_erosion(const ErosionHistory<dim> &history, double from, double end, double first_step,
                               const double &minimum_step,
                               const std::function<void(double, const StepOutcome &, double)> &after_attempt,
                               const std::function<void(ContinuationResult &, const ErosionSegment &)> &on_failure,
                               const std::function<void(double)> &at_landing)
{
  const Scene &scene = history.scene;
  ErosionProgress progress;
  progress.time = from;
  double step = first_step;
  for (const double target : landing_times(scene.erosion, end))
  {
    if (target > progress.time)
    {
      const ErosionSegment to_target = [&](double start, double first, double minimum) {
        return continue_parameter(
          start, target, first, minimum, scene.erosion.maximum_step, scene.solver.maximum_iterations / 4,
          [&](double time, double extrapolation) {
            const auto [fe_max, admissible] = history.equilibrium.set_eroded_fraction(history.field, time);
            if (!admissible)
              throw SceneError(scene.file + ": Erosion/Eroded fraction: fe leaves [0, 1) at t = " +
                               std::to_string(time));
            const StepOutcome outcome = history.equilibrium.solve_step({1.0, &history.materials}, extrapolation);
            if (outcome.converged)
              history.equilibrium.accept_step();
            after_attempt(time, outcome, fe_max);
            return outcome;
          });
      };
      ContinuationResult segment = to_target(progress.time, step, minimum_step);
      if (!segment.reached && on_failure)
        on_failure(segment, to_target);
      progress.iterations += segment.iterations;
      progress.steps += segment.steps;
      progress.cutbacks += segment.cutbacks;
      step = segment.next_step;
      if (!segment.reached)
      {
        progress.time = segment.value;
        progress.next_step = step;
        progress.failed_segment = segment;
        return progress;
      }
      progress.time = target;
    }
    if (at_landing)
      at_landing(target);
  }
  progress.reached = true;
  progress.next_step = step;
  return progress;
}

template <int dim>
ErosionResult erode(const Scene &scene, Equilibrium<dim> &equilibrium, const ErodedFractionField<dim> &field,
                    dealii::ConditionalOStream &log, const std::function<void(const ErosionRecord &)> &after_step,
                    const std::function<void(double)> &at_time)
{
  const ErosionParameters &parameters = scene.erosion;
  ErosionResult result;
  const dealii::Tensor<1, dim> start_monitor = equilibrium.monitor_displacement();
  double first_rate = -1, latest_rate = 0, last_motion = 0;
  const auto after_attempt = [&](double time, const StepOutcome &outcome, double fe_max) {
    if (scene.output.verbose)
      print_residuals(log, outcome);
    if (!outcome.converged)
    {
      log << "  t = " << std::scientific << std::setprecision(4) << time << ": not converged (" << outcome.reason
          << "), step cut back" << std::endl;
      return;
    }
    const double dt = time - result.time;
    const dealii::Tensor<1, dim> monitor = equilibrium.monitor_displacement() - start_monitor;
    latest_rate = std::abs(monitor.norm() - last_motion) / dt;
    last_motion = monitor.norm();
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
  };
  const auto at_landing = [&](double time) {
    const std::vector<double> &times = parameters.strength_reduction_times;
    if (std::find(times.begin(), times.end(), time) != times.end())
      at_time(time);
  };
  const ErosionProgress progress =
    replay_erosion<dim>({scene, equilibrium, equilibrium.materials(), field}, 0.0, parameters.end_time,
                        parameters.first_step, parameters.minimum_step, after_attempt, {}, at_landing);
  if (!progress.reached)
  {
    result.failed_at = progress.failed_segment.failed_at;
    // A limit point: the displacement per unit time grows without bound as it is approached.
    result.rate_ratio = first_rate > 0 ? latest_rate / first_rate : 0.0;
    result.runaway = first_rate > 0 && latest_rate > parameters.runaway_rate_ratio * first_rate;
    result.reason = result.runaway ? "no equilibrium at the minimum step, the monitor running away"
                                   : "no equilibrium at the minimum step without runaway (" +
                                       progress.failed_segment.reason + ")";
    return result;
  }
  result.completed = true;
  return result;
}

template <int dim>
ErosionLimit erode_to_limit(const Scene &scene, Equilibrium<dim> &equilibrium, const ErodedFractionField<dim> &field,
                            const ErosionResult &erosion, dealii::ConditionalOStream &log)
{
  double fe_max = 0;
  const auto request_at = [&](double time) {
    fe_max = equilibrium.set_eroded_fraction(field, time).first;
    return StepRequest{1.0, &equilibrium.materials()};
  };
  LimitPathControls controls = limit_path_controls(scene);  // work-controlled from the start
  controls.parameter_tolerance = scene.limit_point.time_tolerance * scene.erosion.end_time;
  controls.maximum_parameter = scene.erosion.end_time;
  controls.minimum_parameter = 0;
  std::optional<std::pair<double, double>> previous_step;
  if (!erosion.records.empty())
    previous_step = std::make_pair(equilibrium.work_of_last_step(), erosion.records.back().step);
  ErosionLimit result;
  result.path = follow_to_limit<dim>(
    equilibrium, request_at, erosion.time, controls, previous_step, [&](const PathPoint &point, const StepOutcome &outcome) {
      if (!outcome.converged)
      {
        log << "  omega = " << std::scientific << std::setprecision(4) << point.work << ": not converged ("
            << outcome.reason << "), work step halved" << std::endl;
        return;
      }
      log << "  t = " << std::scientific << std::setprecision(6) << point.parameter << ": fe max " << std::fixed
          << std::setprecision(5) << fe_max << ", omega = " << std::scientific << std::setprecision(4) << point.work
          << ", " << outcome.iterations << " iterations (work-controlled)" << std::endl;
      if (scene.output.verbose)
        print_residuals(log, outcome);
    });
  result.fe_max = equilibrium.set_eroded_fraction(field, result.path.verdict.limit).first;
  equilibrium.set_eroded_fraction(field, result.path.points.back().parameter);
  return result;
}

template ErosionProgress replay_erosion(const ErosionHistory<2> &, double, double, double, const double &,
                                        const std::function<void(double, const StepOutcome &, double)> &,
                                        const std::function<void(ContinuationResult &, const ErosionSegment &)> &,
                                        const std::function<void(double)> &);
template ErosionProgress replay_erosion(const ErosionHistory<3> &, double, double, double, const double &,
                                        const std::function<void(double, const StepOutcome &, double)> &,
                                        const std::function<void(ContinuationResult &, const ErosionSegment &)> &,
                                        const std::function<void(double)> &);
template ErosionResult erode(const Scene &, Equilibrium<2> &, const ErodedFractionField<2> &, dealii::ConditionalOStream &,
                             const std::function<void(const ErosionRecord &)> &, const std::function<void(double)> &);
template ErosionResult erode(const Scene &, Equilibrium<3> &, const ErodedFractionField<3> &, dealii::ConditionalOStream &,
                             const std::function<void(const ErosionRecord &)> &, const std::function<void(double)> &);
template ErosionLimit erode_to_limit(const Scene &, Equilibrium<2> &, const ErodedFractionField<2> &, const ErosionResult &,
                                     dealii::ConditionalOStream &);
template ErosionLimit erode_to_limit(const Scene &, Equilibrium<3> &, const ErodedFractionField<3> &, const ErosionResult &,
                                     dealii::ConditionalOStream &);
}  // namespace suffusion::fe
