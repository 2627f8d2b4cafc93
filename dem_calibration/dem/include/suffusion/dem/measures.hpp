#pragma once
// Macroscopic measures of a scene: wall stresses, the Love-Weber stress, strains, porosity,
// coordination numbers, unbalanced force ratio, kinetic energy, and the particles' internal moments.
// Compression positive. Axis 2 (z) is axial: sigma_1 = sigma_zz, sigma_2 = sigma_xx, sigma_3 = sigma_yy.
#include <vector>

#include "suffusion/dem/scene.hpp"

namespace suffusion::dem {

struct Measures {
  Vector3 wall_stress = Vector3::Zero();  // xx, yy, zz from wall forces / wall areas
  Matrix3 love_weber = Matrix3::Zero();   // (1/V) sum_p M^p, contacts with walls included
  Vector3 strain = Vector3::Zero();       // (L0 - L) / L0 per axis
  double volumetric_strain = 0.0;         // (V0 - V) / V0
  double p = 0.0, q = 0.0, eta = 0.0;     // from the wall stresses, axial = z
  double love_weber_p = 0.0, love_weber_q = 0.0;
  double porosity = 0.0;
  double coordination = 0.0;             // 2 N_c / N over particle-particle contacts
  double mechanical_coordination = 0.0;  // without rattlers (< 2 contacts), Thornton
  std::size_t contacts = 0;
  double unbalanced = 0.0;  // mean |resultant force| / mean |contact force|
  double kinetic_energy = 0.0;
  double fe = 0.0;          // extracted mass / initial mass
  std::size_t particle_count = 0;
};

// Requires the forces of the current configuration (Scene::compute_forces or a step).
Measures measure(const Scene& scene);

// m^p = tr(M^p), M^p = -sum_c r_c (x) f_c (r from the centre to the contact point, f on the particle),
// walls included; > 0 for a loaded particle, 0 for a floating one.
std::vector<double> internal_moment_traces(const Scene& scene);

// sin(phi) = 3 eta / (6 + eta): mobilised friction angle in triaxial compression, degrees.
double friction_angle_deg(double eta);

}  // namespace suffusion::dem
