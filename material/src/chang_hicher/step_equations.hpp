#pragma once
// What one step of the Chang–Hicher integrator computes once (StepContext) and at every trial
// stress (Evaluation). Internal to material/src/chang_hicher: the step equations, the local
// Newton and the sub-stepping's sensitivity chain all read them.

#include "suffusion/material/chang_hicher_integrator.hpp"

namespace suffusion::material
{
/// Everything one evaluation of the step equations produces.
struct ChangHicherIntegrator::StepContext
{
  const ChangHicherPointState *start = nullptr;
  double void_ratio = 0;   ///< e at the end of the step (known from the strain)
  double scale = 0;        ///< c = 1/((N/V) l) at the end
  double scale_start = 0;  ///< and at the start
  double tan_phi_mu = 0, tan_phi_0 = 0;  ///< the frictions at the end of the step
  Vector6 target;          ///< ε(σ_n) + Δε: what the elastic–plastic strain of σ_{n+1} must equal
  /// Weights of the end direction t and ratio r in the step's flow direction: ½ and ½ (the
  /// trapezoidal rule) for a plane sheared at the start; 1 and ½ for one pressed but unsheared
  /// (r = 0 there, no direction yet); 1 and 1 for one that carried no force at all (0/0: from
  /// zero stress the exact path is radial and r is constant along it).
  PlaneArray direction_weight, ratio_weight;
  /// The start's share of the flow direction: (1 − α_t) t_n + (tanΦ_0 − (1 − α_r) r_n) n.
  PlaneVectors flow_start;
  PlaneArray sliding_start;  ///< Δ^p_n, zero on padding planes
  /// Hertz–Mindlin only: the start's tangential forces, ∫ df_n/k_n and shear compliance 1/k_t.
  PlaneVectors shear_force_start;
  PlaneArray normal_displacement_start, shear_compliance_start;
};

struct ChangHicherIntegrator::Evaluation
{
  double interlocking;                ///< tan Φ_p at the trial stress
  Vector6 residual;                   ///< ε(σ) − ε_n − Δε
  Matrix6 jacobian;                   ///< ∂residual/∂σ: the algorithmic compliance
  Vector6 residual_void_ratio;        ///< ∂residual/∂e at fixed σ, for the tangent
  PlaneArray sliding;                 ///< Δ^p at the trial stress
  PlaneVectors plastic_increment;     ///< dΔ g per plane
  PlaneVectors direction;             ///< t = f_s/T at the trial stress (0 where unsheared)
  PlaneArray ratio;                   ///< r = T/f_n at the trial stress (0 where unsheared)
};
}  // namespace suffusion::material
