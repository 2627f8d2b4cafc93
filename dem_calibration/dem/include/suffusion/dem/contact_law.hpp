#pragma once
// Linear spring + Coulomb slider (the "pair style"): f_n = k_n u_n, df_t = -k_t du_t, |f_t| <= f_n tan(phi).
// Incremental tangential spring, rotated with the contact frame (tilt and twist), spins included.
#include "suffusion/dem/particles.hpp"

namespace suffusion::dem {

struct ContactLaw {
  double stiffness_per_diameter = 250e6;  // k_n / D (N/m/m), Yade FrictMat young = 500 MPa
  double stiffness_ratio = 0.5;           // k_t / k_n
  double friction_deg = 35.0;             // interparticle friction angle

  // k_n = (k_n/D) * D_pair, D_pair = 2 D1 D2 / (D1 + D2).
  double normal_stiffness(double radius1, double radius2) const {
    return stiffness_per_diameter * 4.0 * radius1 * radius2 / (radius1 + radius2);
  }
  // Wall contacts use the sphere's own diameter.
  double wall_stiffness(double radius) const { return stiffness_per_diameter * 2.0 * radius; }
  double friction_coefficient() const;
};

// Persistent state of one candidate pair (first < second, particle indices).
struct PairState {
  std::uint32_t first = 0;
  std::uint32_t second = 0;
  bool touching = false;
  Vector3 normal = Vector3::Zero();       // unit normal first -> second at the last evaluation
  Vector3 shear_force = Vector3::Zero();  // tangential force on `first`
};

// What one evaluation produces: forces to be reduced per particle, and the new contact state that
// Scene::step commits once the step is taken (so that evaluating twice changes nothing).
struct PairResult {
  bool touching = false;
  Vector3 normal = Vector3::Zero();
  Vector3 shear_force = Vector3::Zero();
  Vector3 force_on_first = Vector3::Zero();
  Vector3 torque_on_first = Vector3::Zero();
  Vector3 torque_on_second = Vector3::Zero();
  double normal_force = 0.0;  // >= 0
  double branch_first = 0.0;  // centre of first -> contact point distance
  double branch_second = 0.0;
};

// Evaluates a pair at the current positions and half-step velocities (pure: `pair` is not changed).
// `friction_coefficient` is law.friction_coefficient(), passed in to be computed once per step.
void evaluate_pair(const ContactLaw& law, double friction_coefficient, const Particles& particles, double time_step,
                   const PairState& pair, PairResult& result);

}  // namespace suffusion::dem
