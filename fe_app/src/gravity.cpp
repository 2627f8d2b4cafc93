#include "suffusion/fe/gravity.hpp"

#include <iomanip>

namespace suffusion::fe
{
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

template ContinuationResult load_by_gravity(const Scene &, Equilibrium<2> &, const MaterialSet &, double, double,
                                            double, dealii::ConditionalOStream &, bool);
template ContinuationResult load_by_gravity(const Scene &, Equilibrium<3> &, const MaterialSet &, double, double,
                                            double, dealii::ConditionalOStream &, bool);
template std::optional<dealii::Tensor<1, 2>> apply_gravity(const Scene &, Equilibrium<2> &, dealii::ConditionalOStream &,
                                                           double *);
template std::optional<dealii::Tensor<1, 3>> apply_gravity(const Scene &, Equilibrium<3> &, dealii::ConditionalOStream &,
                                                           double *);
}  // namespace suffusion::fe
