#include "suffusion/material/chang_hicher_law.hpp"

#include "suffusion/material/law_registry.hpp"
#include "suffusion/material/plane_rule.hpp"

#include <nlohmann/json.hpp>

namespace suffusion::material
{
ChangHicherLaw::ChangHicherLaw(const ChangHicherParameters &parameters) : integrator_(parameters)
{
  PlaneRule rule;
  make_plane_rule(parameters.planes, rule);  // the integrator's constructor has accepted the name
  for (int plane = 0; plane < integrator_.n_planes(); ++plane)
    sliding_weights_[plane] = 2.0 * rule.weights[plane] / parameters.branch_length;
  options_.max_substeps = 4096;
}

double ChangHicherLaw::plastic_measure(const ChangHicherPointState &point) const
{
  double measure = 0;
  for (int plane = 0; plane < integrator_.n_planes(); ++plane)
    measure += sliding_weights_[plane] * point.sliding[plane];
  return measure;
}

std::unique_ptr<MaterialState> ChangHicherLaw::create_state(const Vector6 &stress) const
{
  auto state = std::make_unique<ChangHicherState>();
  state->point_ = integrator_.initial_state(stress, integrator_.parameters().e0);
  state->plastic_measure_ = plastic_measure(state->point_);
  return state;
}

BatchReport ChangHicherLaw::integrate(const PointBatch &batch) const
{
  return integrate_batch<ChangHicherState>(
      batch, [this](const ChangHicherState &start, const Vector6 &increment, const double *eroded_fraction,
                    ChangHicherState &end, Matrix6 *tangent) {
        // A batch without eroded fractions keeps each point's.
        const double fe = eroded_fraction ? *eroded_fraction : start.point_.eroded_fraction;
        const IntegrationReport report =
            integrator_.integrate_substepped(start.point_, increment, fe, end.point_, tangent, options_);
        if (report.status == IntegrationStatus::ok)
        {
          end.plastic_measure_ = plastic_measure(end.point_);
          int yielding = 0;
          for (int plane = 0; plane < integrator_.n_planes(); ++plane)
            yielding += end.point_.sliding[plane] > start.point_.sliding[plane];
          end.yielding_planes_ = yielding;
        }
        return report;
      });
}

Matrix6 ChangHicherLaw::elastic_tangent(const MaterialState &state) const
{
  const ChangHicherPointState &point = ChangHicherState::of(state).point_;
  return integrator_.elastic_tangent(point.stress, point.void_ratio);
}

std::unique_ptr<MaterialLaw> ChangHicherLaw::with_strength_reduced(double factor) const
{
  ChangHicherParameters reduced = integrator_.parameters();
  reduced.phi_mu_deg = reduced_angle_deg(reduced.phi_mu_deg, factor);
  reduced.phi_0_deg = reduced_angle_deg(reduced.phi_0_deg, factor);
  return std::make_unique<ChangHicherLaw>(reduced);
}

std::vector<std::string> ChangHicherLaw::internal_variable_names() const
{
  return {"mobilised_ratio", "yielding_planes"};
}

void ChangHicherLaw::internal_variables(const MaterialState &state, double *values) const
{
  const ChangHicherState &point = ChangHicherState::of(state);
  const double ratio = integrator_.max_mobilised_ratio(point.point_);
  // A plane in tension or sheared without pressure has no finite ratio; it is fully mobilised.
  values[0] = std::isfinite(ratio) ? ratio : 1.0;
  values[1] = point.yielding_planes_;
}

const CardSchema<ChangHicherParameters> &ChangHicherLaw::card_schema()
{
  using tools::closed;
  using tools::open_low;
  using P = ChangHicherParameters;
  static const CardSchema<P> schema =
    CardSchema<P>()
      .text("planes", &P::planes, plane_rule_names(), "contact-plane rule")
      .number("e0", &P::e0, closed(0.1, 5), true, "void ratio where N l³/V = `contact_density`")
      .number("contact_density", &P::contact_density, closed(0.01, 100), true, "N l³/V at `e0`")
      .number("branch_length", &P::branch_length, closed(1e-6, 1, "m"), true, "l = mean diameter")
      .text("contact_elasticity", &P::contact_elasticity, {"linear", "hertz-mindlin"},
            "contact stiffness: constant, or k = k0 (f_n/(G_g l²))^n")
      .number("grain_shear_modulus", &P::grain_shear_modulus, closed(1e6, 1e12, "Pa"), true,
              "G_g; rejected on a linear card (it would be ignored)")
      .only_with("contact_elasticity", "hertz-mindlin")
      .number("hertz_exponent", &P::hertz_exponent, closed(0, 0.9), false, "n", "1/3 (Hertz)")
      .only_with("contact_elasticity", "hertz-mindlin")
      .number("kn_over_d", &P::kn_over_d, closed(1e3, 1e12, "Pa"), true, "k_n/D (k_n0/D with Hertz–Mindlin)")
      .number("kt_over_kn", &P::kt_over_kn, open_low(0, 10), true, "k_t/k_n")
      .number("kp_over_kn", &P::kp_over_kn, closed(1e-6, 1e3), true,
              "k_p/k_n (a constant k_p; relative to k_n0 with Hertz–Mindlin)")
      .number("e_ref", &P::e_ref, closed(0.1, 5), true, "critical state line e_c = e_ref − λ log10(p'/p_ref)")
      .number("p_ref", &P::p_ref, closed(1, 1e9, "Pa"), true, "its reference mean stress")
      .number("lambda", &P::lambda, closed(0, 1), true, "its slope λ")
      .number("phi_mu_deg", &P::phi_mu_deg, open_low(0, 89, "deg"), true, "inter-particle friction Φ_μ")
      .number("phi_0_deg", &P::phi_0_deg, closed(0, 89, "deg"), true, "dilatancy angle Φ_0")
      .number("m", &P::m, closed(0, 20), true, "interlocking exponent")
      .number("p_floor", &P::p_floor, open_low(0, 1e6, "Pa"), false,
              "floor of p' in the critical state line; with Hertz–Mindlin also the stiffness floor")
      .number("tolerance", &P::tolerance, closed(1e-12, 0.1), false,
              "relative stress error per increment (`suffusion-point --tol` overrides)");
  return schema;
}

nlohmann::json to_json(const ChangHicherParameters &parameters)
{
  nlohmann::json card = ChangHicherLaw::card_schema().write(parameters);
  card["model"] = "chang-hicher";
  return card;
}

LawRegistration chang_hicher_registration()
{
  return make_registration<ChangHicherLaw>(
    "chang-hicher", "the erosion-aware Chang–Hicher micromechanical law (material/docs/model.md)");
}
}  // namespace suffusion::material
