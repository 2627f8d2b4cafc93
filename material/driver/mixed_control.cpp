#include "mixed_control.hpp"

#include <Eigen/LU>

#include <cmath>

namespace suffusion::material
{
MaterialPoint::MaterialPoint(const ChangHicherIntegrator &law, const ChangHicherPointState &state)
  : law_(law), state_(state), tangent_(law.elastic_tangent(state.stress, state.void_ratio))
{
}

bool MaterialPoint::attempt(const ControlledStep &step, ChangHicherPointState &end,
                            Vector6 &strain_increment)
{
  IntegrationOptions options;
  options.tolerance = tolerance;
  if (max_substeps > 0)
    options.max_substeps = max_substeps;
  int free[6], n_free = 0;
  for (int a = 0; a < 6; ++a)
    if (step.stress_controlled[a])
      free[n_free++] = a;

  // Predictor: the last tangent, solved for the stress-controlled components.
  strain_increment = step.strain_increment;
  for (int i = 0; i < n_free; ++i)
    strain_increment[free[i]] = 0;
  Eigen::MatrixXd block(n_free, n_free);
  Eigen::VectorXd gap(n_free);
  auto solve_free = [&](const Matrix6 &tangent, const Vector6 &stress_gap) {
    for (int i = 0; i < n_free; ++i)
    {
      gap[i] = stress_gap[free[i]];
      for (int j = 0; j < n_free; ++j)
        block(i, j) = tangent(free[i], free[j]);
    }
    const Eigen::VectorXd correction = block.partialPivLu().solve(gap);
    for (int i = 0; i < n_free; ++i)
      strain_increment[free[i]] += correction[i];
  };
  if (n_free > 0)
    solve_free(tangent_, step.stress_end - state_.stress - tangent_ * strain_increment);

  const double scale = std::max(state_.stress.cwiseAbs().maxCoeff(),
                                step.stress_end.cwiseAbs().maxCoeff()) + law_.parameters().p_floor;
  Matrix6 tangent;
  for (int iteration = 0; iteration < 25; ++iteration)
  {
    const IntegrationReport report = law_.integrate_substepped(
      state_, strain_increment, step.eroded_fraction_end, end, &tangent, options);
    updates_ += report.substeps;
    if (report.status != IntegrationStatus::ok)
      return false;
    Vector6 stress_gap = Vector6::Zero();
    double largest = 0;
    for (int i = 0; i < n_free; ++i)
    {
      stress_gap[free[i]] = step.stress_end[free[i]] - end.stress[free[i]];
      largest = std::max(largest, std::abs(stress_gap[free[i]]));
    }
    if (largest <= 1e-9 * scale)
    {
      tangent_ = tangent;
      return true;
    }
    solve_free(tangent, stress_gap);
    if (!strain_increment.allFinite())
      return false;
  }
  return false;
}

bool MaterialPoint::apply(const ControlledStep &step, double min_fraction)
{
  // The step is cut into parts whose size halves on failure and doubles back on success.
  double done = 0, fraction = 1;
  const Vector6 stress_start = state_.stress;
  const double fe_start = state_.eroded_fraction;
  while (done < 1)
  {
    fraction = std::min(fraction, 1 - done);
    const double reach = done + fraction >= 1 - 1e-12 ? 1 : done + fraction;
    ControlledStep part = step;
    part.strain_increment = step.strain_increment * fraction;
    part.stress_end = stress_start + reach * (step.stress_end - stress_start);
    part.eroded_fraction_end = fe_start + reach * (step.eroded_fraction_end - fe_start);
    ChangHicherPointState end;
    Vector6 increment;
    if (attempt(part, end, increment))
    {
      state_ = end;
      strain_ += increment;
      done = reach;
      fraction *= 2;
      continue;
    }
    fraction *= 0.5;
    if (fraction < min_fraction)
      return false;
  }
  return true;
}
}  // namespace suffusion::material
