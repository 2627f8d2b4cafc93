// The contacts' elasticity: linear, or Hertz–Mindlin with a stiffness floor; the elastic tangent
// and the isotropic elastic response that starts a step's Newton from an admissible stress.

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

void ChangHicherIntegrator::hertz_mindlin_normal(const PlaneArray &normal_force, int lanes, NormalCompliance &out) const
{
  const auto f = normal_force.head(lanes);
  PlaneArray floored_force;
  auto floored = floored_force.head(lanes), compliance = out.compliance.head(lanes);
  floored = f.max(floor_force_);
  // 1/k_n = (G_g l² / f_n)^n / k_n0, through exp and log: Eigen vectorises those, not pow.
  compliance = (hertz_exponent_ * (hertz_reference_force_ / floored).log()).exp() / normal_stiffness_;
  // ∫ df/k_n: linear up to the floor force, then (f/k_n(f) − f_floor/k_n(f_floor))/(1 − n) more.
  const double floor_displacement = floor_force_ * floor_compliance_;
  out.displacement.head(lanes) = floor_displacement +
                                 (floored * compliance - floor_displacement) / (1 - hertz_exponent_) +
                                 (f - floored) * floor_compliance_;
  out.slope.head(lanes) = (f > floor_force_).cast<double>() * (-hertz_exponent_) * compliance / floored;
}

double ChangHicherIntegrator::isotropic_mean_stress(double mean_stress_start, double scale_start,
                                             double volume_strain, double scale_end) const
{
  // Under an isotropic p every plane carries f_n = 3 c p and tr ε^e = (3/l) ∫ df_n/k_n.
  const double l = parameters_.branch_length;
  const double force_start = 3 * scale_start * std::max(mean_stress_start, 0.0);
  double displacement_end;  // ∫ df_n/k_n at the end
  if (!hertz_mindlin_)
  {
    displacement_end = force_start / normal_stiffness_ + l * volume_strain / 3;
    return displacement_end * normal_stiffness_ / (3 * scale_end);
  }
  NormalCompliance start;  // one plane suffices: all carry the same force
  hertz_mindlin_normal(PlaneArray::Constant(force_start), 1, start);
  displacement_end = start.displacement[0] + l * volume_strain / 3;
  // Invert ∫ df/k_n = f_floor/k_floor + (F^n f^(1−n)/k_n0 − f_floor/k_floor)/(1 − n) above the floor.
  const double floor_displacement = floor_force_ * floor_compliance_;
  if (displacement_end <= floor_displacement)
    return displacement_end / floor_compliance_ / (3 * scale_end);
  const double n = hertz_exponent_;
  const double power = normal_stiffness_ / std::pow(hertz_reference_force_, n) *
                       (floor_displacement + (1 - n) * (displacement_end - floor_displacement));
  return std::pow(power, 1 / (1 - n)) / (3 * scale_end);
}

Matrix6 ChangHicherIntegrator::elastic_tangent(const Vector6 &stress, double e) const
{
  const double c = force_scale(e), l = parameters_.branch_length;
  if (!hertz_mindlin_)
    return (c / l * elastic_compliance_unit_).inverse();
  // Σ (w c/l) Pᵀ [s_t I + (s_n − s_t) n ⊗ n] P at the stress's normal forces.
  const int lanes = lane_count_;
  const LocalForces forces = local_forces(c, stress);
  NormalCompliance normal;
  hertz_mindlin_normal(forces.normal, lanes, normal);
  const PlaneVectors &n = columns_.normal;
  Eigen::Array<double, padded_planes, 9> local_compliance;
  for (int k = 0; k < lanes; ++k)
  {
    const double scale = columns_.weight[k] * (c / l), shear_compliance = normal.compliance[k] / parameters_.kt_over_kn;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        local_compliance(k, 3 * i + j) =
          scale * ((normal.compliance[k] - shear_compliance) * n(k, i) * n(k, j) + (i == j ? shear_compliance : 0.0));
  }
  Matrix6 compliance = Matrix6::Zero();
  add_spread_moments(compliance, plane_sums(columns_.dual_products, local_compliance, lanes));
  return compliance.inverse();
}
}  // namespace suffusion::material
