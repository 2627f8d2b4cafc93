#pragma once
// Plain forward Euler on the Chang–Hicher law's continuum tangent with equal sub-steps and no
// error control: the baseline of the speed/error benchmark, not for production use.

#include "suffusion/material/chang_hicher_integrator.hpp"

namespace suffusion::material
{
/// `substeps` equal explicit sub-steps of the increment (fe interpolated linearly); failed where
/// a sub-step leaves the admissible set. The end state carries no tangent.
IntegrationReport integrate_forward_euler(const ChangHicherIntegrator &integrator, const ChangHicherPointState &start,
                                          const Vector6 &strain_increment, double eroded_fraction_end, int substeps,
                                          ChangHicherPointState &end);
}  // namespace suffusion::material
