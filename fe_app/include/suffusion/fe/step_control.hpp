#pragma once
// The one loop every stage uses: a parameter (the gravity factor, the time t, the strength
// reduction factor F) advanced towards a target in steps that grow after an easy solve and halve
// after a failed one, until the step would fall below its minimum.

#include "suffusion/fe/equilibrium.hpp"

#include <deal.II/base/conditional_ostream.h>

#include <cmath>
#include <functional>
#include <string>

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
/// converged state: a failure from far away says nothing about a closer start. So only a failure
/// at a step below `minimum_step` stops the continuation, and the value it failed at bounds the
/// parameter.
ContinuationResult continue_parameter(double from, double to, double first_step, double minimum_step,
                                      double maximum_step, unsigned int easy_iterations,
                                      const std::function<StepOutcome(double, double)> &attempt);

/// Two continuations of one stage, the second going on where the first stopped (with the
/// first's reason where the second had none to give: it stopped before trying a step).
ContinuationResult joined(const ContinuationResult &first, ContinuationResult second);

/// The relative residual norms of one step's Newton iterations (Output/Verbose).
void print_residuals(dealii::ConditionalOStream &log, const StepOutcome &outcome);
}  // namespace suffusion::fe
