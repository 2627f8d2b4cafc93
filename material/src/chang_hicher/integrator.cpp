// The Chang–Hicher integrator's packing: its planes and their weights, the static hypothesis
// (the force on every plane at a stress), virgin states and the mobilisation of a state.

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

namespace
{
constexpr double degree = M_PI / 180.0;
}  // namespace

ChangHicherIntegrator::ChangHicherIntegrator(const ChangHicherParameters &parameters) : parameters_(parameters)
{
  PlaneRule rule;
  if (!make_plane_rule(parameters.planes, rule))
    throw std::invalid_argument("unknown contact-plane rule '" + parameters.planes + "'");
  if (static_cast<int>(rule.normals.size()) > max_planes)
    throw std::invalid_argument("contact-plane rule '" + parameters.planes + "' has too many planes");

  // The fabric of the rule; exactly I/3 for the Bažant–Oh rules, kept general so that the
  // static hypothesis stays exact (σ = (N l/V) Σ w f ⊗ n) for any rule.
  Matrix3 fabric = Matrix3::Zero();
  for (std::size_t a = 0; a < rule.normals.size(); ++a)
    fabric += rule.weights[a] * rule.normals[a] * rule.normals[a].transpose();
  const Matrix3 fabric_inverse = fabric.inverse();

  normal_stiffness_ = parameters.kn_over_d * parameters.branch_length;
  tangential_stiffness_ = parameters.kt_over_kn * normal_stiffness_;
  plastic_stiffness_ = parameters.kp_over_kn * normal_stiffness_;
  inverse_plastic_stiffness_ = 1.0 / plastic_stiffness_;
  hertz_mindlin_ = parameters.contact_elasticity == "hertz-mindlin";
  if (!hertz_mindlin_ && parameters.contact_elasticity != "linear")
    throw std::invalid_argument("unknown contact elasticity '" + parameters.contact_elasticity + "'");
  if (hertz_mindlin_)
  {
    if (!(parameters.grain_shear_modulus > 0) || !(parameters.hertz_exponent >= 0 && parameters.hertz_exponent < 1))
      throw std::invalid_argument("Hertz–Mindlin contacts need G_g > 0 and 0 <= n < 1");
    const double l = parameters.branch_length;
    hertz_exponent_ = parameters.hertz_exponent;
    hertz_reference_force_ = parameters.grain_shear_modulus * l * l;
    // f_n = 3 c p under an isotropic p (the Bažant–Oh fabric is I/3), with c = l²/ρ at e0.
    floor_force_ = 3 * parameters.p_floor * l * l / parameters.contact_density;
    floor_compliance_ = std::pow(hertz_reference_force_ / floor_force_, hertz_exponent_) / normal_stiffness_;
  }
  tan_phi_mu_ = std::tan(parameters.phi_mu_deg * degree);
  tan_phi_0_ = std::tan(parameters.phi_0_deg * degree);

  plane_count_ = static_cast<int>(rule.normals.size());
  lane_count_ = (plane_count_ + 1) / 2 * 2;
  elastic_compliance_unit_.setZero();
  columns_.normal.setZero();
  columns_.dual.setZero();
  columns_.weight.setZero();
  for (int k = 0; k < plane_count_; ++k)
  {
    const Vector3 &normal = rule.normals[k];
    const Vector3 dual = fabric_inverse * normal;
    const Eigen::Matrix<double, 3, 6> spread = spread_matrix(dual);
    const Matrix3 contact_compliance =
      Matrix3::Identity() / tangential_stiffness_ +
      (1.0 / normal_stiffness_ - 1.0 / tangential_stiffness_) * normal * normal.transpose();
    elastic_compliance_unit_ += rule.weights[k] * spread.transpose() * contact_compliance * spread;
    columns_.normal.row(k) = normal.transpose().array();
    columns_.dual.row(k) = dual.transpose().array();
    columns_.weight[k] = rule.weights[k];
  }
  columns_.dual_products = symmetric_products(columns_.dual, columns_.dual);
  columns_.dual_products.rightCols<3>() *= 0.5;  // m_p m_q, not the symmetric sum 2 m_p m_q
}

ChangHicherIntegrator::LocalForces ChangHicherIntegrator::local_forces(double scale, const Vector6 &stress) const
{
  const PlaneVectors &m = columns_.dual, &n = columns_.normal;
  // Filled as a local and returned as a copy: the compiler cannot tell the caller's object from
  // the law's arrays and would not vectorise the loop.
  LocalForces forces;
  const Vector6 scaled_stress = scale * stress;
  const int lanes = lane_count_;
  for (int k = 0; k < lanes; ++k)
  {
    const PlaneForce f = plane_force(scaled_stress, m(k, 0), m(k, 1), m(k, 2), n(k, 0), n(k, 1), n(k, 2));
    forces.normal[k] = f.normal, forces.shear[k] = f.shear;
    forces.shear_force(k, 0) = f.x, forces.shear_force(k, 1) = f.y, forces.shear_force(k, 2) = f.z;
  }
  return LocalForces(forces);
}

ChangHicherPointState ChangHicherIntegrator::initial_state(const Vector6 &stress, double void_ratio) const
{
  ChangHicherPointState state;
  state.stress = stress;
  state.void_ratio = void_ratio;
  state.eroded_fraction = 0;
  state.specific_volume = 1 + void_ratio;
  state.tan_phi_mu = tan_phi_mu_;
  state.tan_phi_0 = tan_phi_0_;
  // Each plane starts on its hardening curve, as after a monotonic loading to this stress, so
  // that an anisotropic initial stress is not an instant jump of sliding in the first step. The
  // plastic displacements start at zero: only their increments enter the strain.
  const double a = interlocking_friction(void_ratio, mean_stress(stress));
  const LocalForces forces = local_forces(force_scale(void_ratio), stress);
  for (int k = 0; k < n_planes(); ++k)
  {
    state.plastic_displacement[k].setZero();
    const double shear = forces.shear[k], fn = forces.normal[k];
    const double r = fn > 0 ? shear / fn : 0.0;
    state.sliding[k] = r > 0 && r < a ? shear * a / (plastic_stiffness_ * (a - r)) : 0.0;
  }
  return state;
}

double ChangHicherIntegrator::force_scale(double e) const
{
  // c = 1/((N/V) l) with N/V = (N/V)_0 (1+e0) e0 / ((1+e) e) (seed Eq. 14), (N/V)_0 = ρ / l³.
  const double l = parameters_.branch_length, e0 = parameters_.e0;
  return l * l / parameters_.contact_density * (1 + e) * e / ((1 + e0) * e0);
}

double ChangHicherIntegrator::force_scale_log_derivative(double e) const
{
  return (1 + 2 * e) / ((1 + e) * e);
}

double ChangHicherIntegrator::max_mobilised_ratio(const ChangHicherPointState &state) const
{
  return largest_plane_ratio(state.stress) / interlocking_friction(state.void_ratio, mean_stress(state.stress));
}

double ChangHicherIntegrator::largest_plane_ratio(const Vector6 &stress) const
{
  const LocalForces forces = local_forces(1.0, stress);
  double largest = 0;
  for (int k = 0; k < n_planes(); ++k)
  {
    const double fn = forces.normal[k], shear = forces.shear[k];
    if (fn < 0 || (shear > 0 && !(fn > 0)))
      return HUGE_VAL;
    if (shear > 0)
      largest = std::max(largest, shear / fn);
  }
  return largest;
}
}  // namespace suffusion::material
