// The critical state: the critical void ratio e_c(p') and the interlocking friction
// tan Φ_p = (e_c/e)^m tan Φ_μ that it gives, with their derivatives.

#include "suffusion/material/chang_hicher_integrator.hpp"

#include "plane_sums.hpp"
#include "step_equations.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace suffusion::material
{
using namespace chang_hicher;

double ChangHicherIntegrator::critical_void_ratio(double mean_stress) const
{
  const double p = std::max(mean_stress, parameters_.p_floor);
  return parameters_.e_ref - parameters_.lambda * std::log10(p / parameters_.p_ref);
}

void ChangHicherIntegrator::interlocking(double e, double mean_stress, double tan_phi_mu, double &tan_phi_p,
                                  double &d_mean_stress, double &d_void_ratio) const
{
  // A critical void ratio at or below zero (p' beyond ~1e19 Pa for the seed card) has no meaning;
  // holding it at a tiny positive value keeps tan Φ_p finite and the derivatives consistent.
  const double e_c = std::max(critical_void_ratio(mean_stress), 1e-6);
  const double m = parameters_.m;
  tan_phi_p = std::pow(e_c / e, m) * tan_phi_mu;
  d_void_ratio = -m * tan_phi_p / e;
  d_mean_stress = mean_stress > parameters_.p_floor && e_c > 1e-6
                    ? -m * tan_phi_p / e_c * parameters_.lambda / (mean_stress * std::log(10.0))
                    : 0.0;
}

double ChangHicherIntegrator::interlocking_friction(double e, double mean_stress, double tan_phi_mu) const
{
  double tan_phi_p, unused_p, unused_e;
  interlocking(e, mean_stress, tan_phi_mu, tan_phi_p, unused_p, unused_e);
  return tan_phi_p;
}

double ChangHicherIntegrator::interlocking_friction(double e, double mean_stress) const
{
  return interlocking_friction(e, mean_stress, tan_phi_mu_);
}

ChangHicherIntegrator::Frictions ChangHicherIntegrator::frictions_of(const ChangHicherPointState &state) const
{
  return state.tan_phi_mu > 0 ? Frictions{state.tan_phi_mu, state.tan_phi_0} : own_frictions();
}
}  // namespace suffusion::material
