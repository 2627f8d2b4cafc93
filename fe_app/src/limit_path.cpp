#include "suffusion/fe/limit_path.hpp"

#include <algorithm>
#include <cmath>

namespace suffusion::fe
{
LimitPathControls limit_path_controls(const Scene &scene)
{
  const LimitPointParameters &limit = scene.limit_point;
  LimitPathControls controls;
  controls.bend = limit.bend;
  controls.minimum_work_step_ratio = limit.minimum_work_step;
  controls.maximum_steps = limit.maximum_steps;
  controls.flat_slope = limit.flat_slope;
  controls.perturbation = limit.perturbation;
  controls.easy_iterations = scene.solver.maximum_iterations / 4;
  return controls;
}

LimitVerdict judge_path(const std::vector<PathPoint> &points, const LimitPathControls &controls)
{
  LimitVerdict verdict;
  if (points.empty())
  {
    verdict.how = "no point";
    return verdict;
  }
  const auto largest = std::max_element(points.begin(), points.end(),
                                        [](const PathPoint &a, const PathPoint &b) { return a.parameter < b.parameter; });
  verdict.limit = largest->parameter;
  if (points.size() < 3)
  {
    verdict.how = "too few points";
    return verdict;
  }
  const PathPoint &last = points.back(), &before = points[points.size() - 2];
  if (last.parameter < largest->parameter - controls.parameter_tolerance)
  {
    verdict.reached = true;
    verdict.how = "peak";
    return verdict;
  }
  const double first_slope = (points[1].parameter - points[0].parameter) / (points[1].work - points[0].work);
  const double last_slope = (last.parameter - before.parameter) / (last.work - before.work);
  if (std::abs(last.parameter - before.parameter) < controls.parameter_tolerance &&
      std::abs(last_slope) <= controls.flat_slope * std::abs(first_slope))
  {
    verdict.reached = true;
    verdict.how = "plateau";
    return verdict;
  }
  verdict.how = "still rising";
  return verdict;
}

template <int dim>
LimitPath follow_to_limit(Equilibrium<dim> &equilibrium, const std::function<StepRequest(double)> &request_at,
                          double start, const LimitPathControls &controls,
                          std::optional<std::pair<double, double>> previous_step,
                          const std::function<void(const PathPoint &, const StepOutcome &)> &log_step)
{
  LimitPath path;
  path.points.push_back({equilibrium.work(), start, false});
  const auto accept = [&](double parameter, const StepOutcome &outcome, bool controlled) {
    equilibrium.accept_step();
    path.points.push_back({equilibrium.work(), parameter, controlled});
    path.mechanism = equilibrium.last_accepted_increment();
    if (log_step)
      log_step(path.points.back(), outcome);
  };
  const auto stop = [&](const std::string &why) {
    path.verdict = judge_path(path.points, controls);
    if (!path.verdict.reached)
      path.verdict.how = why;
    return path;
  };

  // Steps with p prescribed while the response is stiff: there ∂R/∂p barely moves the work (an
  // elastic dike does not move when its strength is reduced), and the bordered system is
  // singular. Each step doubles after an easy solve and halves after a failure.
  double parameter_step = controls.first_parameter_step;
  std::optional<double> first_secant;
  while (parameter_step > 0 && path.points.size() <= controls.maximum_steps)
  {
    // A copy: accept() appends to the points.
    const PathPoint last = path.points.back();
    const double target = std::min(last.parameter + parameter_step, controls.maximum_parameter);
    const double extrapolation = previous_step ? (target - last.parameter) / previous_step->second : 0.0;
    const StepOutcome outcome = equilibrium.solve_step(request_at(target), extrapolation);
    if (!outcome.converged)
    {
      if (log_step)
        log_step({last.work, target, false}, outcome);
      if (previous_step)
        break;  // the work-controlled steps go on from the last converged one
      parameter_step *= 0.5;
      if (parameter_step < 1e-3 * controls.first_parameter_step)
        return stop("no equilibrium under the first steps in the parameter: " + outcome.reason);
      continue;
    }
    accept(target, outcome, false);
    const double work_step = equilibrium.work_of_last_step();
    previous_step = std::make_pair(work_step, target - last.parameter);
    if (target >= controls.maximum_parameter)
      return stop("at the largest parameter asked about");
    const double secant = previous_step->second / work_step;
    if (!first_secant)
      first_secant = secant;
    else if (!(std::abs(secant) > controls.bend * std::abs(*first_secant)))
      break;
    if (outcome.iterations <= controls.easy_iterations)
      parameter_step *= 2;
  }
  if (!previous_step || !(std::abs(previous_step->first) > 0))
    return stop("no step to start the work-controlled path from");

  // Work-controlled steps: the predictor extrapolates the last step's (Δu, Δp).
  double work_step = previous_step->first;
  const double minimum_work_step = controls.minimum_work_step_ratio * std::abs(work_step);
  while (path.points.size() <= controls.maximum_steps)
  {
    const PathPoint last = path.points.back();
    const double scale = work_step / previous_step->first;
    ControlledStep step;
    step.work = last.work + work_step;
    step.parameter = last.parameter + scale * previous_step->second;
    step.perturbation = controls.perturbation * std::max(std::abs(last.parameter), 1.0);
    step.request_at = request_at;
    step.lowest = controls.minimum_parameter;
    // An iterate may overshoot the largest value asked about (the path stops after it), not run off.
    step.highest = controls.maximum_parameter + std::abs(controls.maximum_parameter - last.parameter);
    const StepOutcome outcome = equilibrium.solve_controlled_step(step, scale);
    if (!outcome.converged)
    {
      if (log_step)
        log_step({step.work, step.parameter, true}, outcome);
      work_step *= 0.5;
      if (std::abs(work_step) < minimum_work_step)
        return stop("no equilibrium at the smallest work step (" + outcome.reason + ")");
      continue;
    }
    accept(step.parameter, outcome, true);
    previous_step = std::make_pair(work_step, step.parameter - last.parameter);
    const LimitVerdict verdict = judge_path(path.points, controls);
    if (verdict.reached)
    {
      path.verdict = verdict;
      return path;
    }
    if (step.parameter >= controls.maximum_parameter)
      return stop("beyond the largest parameter asked about");
    if (outcome.iterations <= controls.easy_iterations)
      work_step *= 2;
  }
  return stop("no limit in " + std::to_string(controls.maximum_steps) + " steps");
}

template LimitPath follow_to_limit(Equilibrium<2> &, const std::function<StepRequest(double)> &, double,
                                   const LimitPathControls &, std::optional<std::pair<double, double>>,
                                   const std::function<void(const PathPoint &, const StepOutcome &)> &);
template LimitPath follow_to_limit(Equilibrium<3> &, const std::function<StepRequest(double)> &, double,
                                   const LimitPathControls &, std::optional<std::pair<double, double>>,
                                   const std::function<void(const PathPoint &, const StepOutcome &)> &);
}  // namespace suffusion::fe
