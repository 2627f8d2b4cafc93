#include "forward_euler.hpp"

namespace suffusion::material
{
IntegrationReport integrate_forward_euler(const ChangHicherIntegrator &integrator, const ChangHicherPointState &start,
                                          const Vector6 &strain_increment, double eroded_fraction_end, int substeps,
                                          ChangHicherPointState &end)
{
  IntegrationReport report;
  ChangHicherPointState current = start;
  const Vector6 increment = strain_increment / substeps;
  for (int k = 0; k < substeps; ++k)
  {
    const double fe = start.eroded_fraction + (eroded_fraction_end - start.eroded_fraction) * (k + 1) / substeps;
    Matrix6 tangent;
    if (!integrator.continuum_tangent(current, tangent))
    {
      report.status = IntegrationStatus::failed;
      return report;
    }
    // The history follows the explicit stress (the sliding is a function of it).
    const Vector6 stress = current.stress + tangent * increment;
    if (!integrator.state_at_stress(current, increment, fe, stress, current))
    {
      report.status = IntegrationStatus::failed;
      return report;
    }
  }
  report.substeps = substeps;
  end = current;
  end.tangent.setZero();  // the continuum tangents of the sub-steps are not kept
  end.error_coefficient = 0;
  return report;
}
}  // namespace suffusion::material
