#include "suffusion/fe/step_control.hpp"

#include <algorithm>
#include <iomanip>

namespace suffusion::fe
{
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

void print_residuals(dealii::ConditionalOStream &log, const StepOutcome &outcome)
{
  log << "    residuals";
  for (const double residual : outcome.residuals)
    log << ' ' << std::scientific << std::setprecision(2) << residual;
  log << std::endl;
}
}  // namespace suffusion::fe
