#pragma once
// A limit point as the end of a continuation path (Sysala et al., IJNAMG 45 (2021) 2388–2407):
// the work of the prescribed loads ω = f·u grows step by step, and a parameter p — the strength
// reduction factor λ or the erosion's time t — is solved for with the displacement. The limit is
// the largest p along the path: where p(ω) flattens (a plastic mechanism: more motion needs no
// more reduction) or peaks (past it equilibrium needs less, not more). A Newton solve that fails
// is retried with a smaller work step; a path that cannot go on reports that no limit was reached
// and where it stopped.

#include "suffusion/fe/equilibrium.hpp"

#include <deal.II/base/conditional_ostream.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace suffusion::fe
{
/// One converged state of a path.
struct PathPoint
{
  double work = 0;       ///< ω = f·u [J/m in 2D, J in 3D]
  double parameter = 0;  ///< λ or t
  bool controlled = false;  ///< solved with ω prescribed (false: with p prescribed)
};

/// The controls of a path (Limit point in a scene).
struct LimitPathControls
{
  /// Steps with p prescribed while p(ω) is steep: the first's size in p (0: none, the path starts
  /// work-controlled from the caller's last step).
  double first_parameter_step = 0;
  /// The path turns to work control once the secant dp/dω has fallen below this fraction of
  /// its first value, or a step with p prescribed fails.
  double bend = 0.5;
  double minimum_work_step_ratio = 1e-3;  ///< of the first work step: the smallest tried
  unsigned int maximum_steps = 60;
  /// The limit is reached where dp/dω has fallen below this fraction of the path's first slope
  /// and the last step moved p by less than `parameter_tolerance`.
  double flat_slope = 1e-3;
  double parameter_tolerance = 1e-3;
  double maximum_parameter = HUGE_VAL;  ///< the path stops beyond it (no limit below it)
  double minimum_parameter = -HUGE_VAL;  ///< iterates below it are refused (λ > 0, t ≥ 0)
  double perturbation = 1e-6;           ///< the finite-difference step of ∂R/∂p
  unsigned int easy_iterations = 6;     ///< a step this easy doubles the next work step
};

/// The controls every path of a scene shares (Limit point, and the Newton iterations that count as
/// easy); each path sets its own tolerance, range and first step.
LimitPathControls limit_path_controls(const Scene &scene);

/// What the points of a path say about its limit.
struct LimitVerdict
{
  bool reached = false;
  double limit = 0;     ///< the largest p along the path
  std::string how;      ///< "peak", "plateau", or why not reached
};

/// The verdict on a path so far (a pure function of its points, tested on made-up curves):
/// a peak when p has fallen below its largest value by more than the tolerance, a plateau when the
/// last slope dp/dω is below flat_slope times the first and the last step moved p by less than
/// the tolerance.
LimitVerdict judge_path(const std::vector<PathPoint> &points, const LimitPathControls &controls);

/// A path's points, its verdict, and the motion at its end.
struct LimitPath
{
  std::vector<PathPoint> points;
  LimitVerdict verdict;
  /// The displacement increment of the last converged step: the mechanism at the limit.
  std::optional<dealii::TrilinosWrappers::MPI::Vector> mechanism;
};

/// Follows the path from the converged state at parameter `start` until the verdict is in,
/// the parameter passes its maximum, or no step can be taken; every converged step is accepted.
/// `request_at(p)` gives the load and the materials at p. With no steps in p prescribed the first
/// work step is that of `previous_step` = (Δω, Δp) of the caller's last step. `log_step(point,
/// outcome)` follows every step tried, converged (accepted) or not.
template <int dim>
LimitPath follow_to_limit(Equilibrium<dim> &equilibrium, const std::function<StepRequest(double)> &request_at,
                          double start, const LimitPathControls &controls,
                          std::optional<std::pair<double, double>> previous_step,
                          const std::function<void(const PathPoint &, const StepOutcome &)> &log_step);
}  // namespace suffusion::fe
