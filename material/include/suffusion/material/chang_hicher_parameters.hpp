#pragma once
// The parameters of the erosion-aware Chang–Hicher law, as its card gives them (material/docs/
// model.md); their keys, ranges and meanings are declared in chang_hicher_law.cpp.

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace suffusion::material
{
/// Defaults are the seed's Table 2.
struct ChangHicherParameters
{
  std::string planes = "bazant-oh-37";  ///< contact-plane integration rule
  double e0 = 0.631;                    ///< void ratio at which contact_density is given
  double contact_density = 3.14;        ///< N l³ / V at e0
  double branch_length = 1e-3;          ///< l = mean particle diameter [m]
  /// "linear" (the seed's DEM contacts) or "hertz-mindlin": k = k0 (f_n / (G_g l²))^n, with the
  /// stiffness held at its value for the contact force of an isotropic p_floor below that force.
  std::string contact_elasticity = "linear";
  double kn_over_d = 250e6;             ///< normal contact stiffness (k_n0 for Hertz–Mindlin) per unit diameter [Pa]
  double kt_over_kn = 0.5;              ///< tangential / normal contact stiffness
  /// Plastic hardening stiffness k_p / k_n, a constant: with Hertz–Mindlin contacts it is relative
  /// to k_n0, the stiffness at f_n = G_g l², so it is then typically much below 1.
  double kp_over_kn = 1.0;
  double grain_shear_modulus = 0;       ///< G_g [Pa], Hertz–Mindlin only (required there)
  double hertz_exponent = 1.0 / 3.0;    ///< n, Hertz–Mindlin only (1/3: Hertz's sphere contact)
  double e_ref = 0.78;                  ///< critical state line: void ratio at p_ref
  double p_ref = 1e4;                   ///< critical state line: reference mean stress [Pa]
  double lambda = 0.05;                 ///< critical state line slope (log10)
  double phi_mu_deg = 19.0;             ///< inter-particle friction angle Φ_μ
  double phi_0_deg = 19.0;              ///< dilatancy angle Φ_0
  double m = 3.0;                       ///< interlocking exponent
  /// Floor on p' in the critical state line: below it e_c is held at e_c(p_floor), so that the
  /// surface of a slope (p' → 0) keeps a finite interlocking instead of log(0).
  double p_floor = 100.0;
  /// Relative stress error per step that the integrator accepts before it asks for sub-steps.
  double tolerance = 1e-6;
};

/// The card of the parameters as JSON (every key, the defaulted ones included).
nlohmann::json to_json(const ChangHicherParameters &parameters);
}  // namespace suffusion::material
