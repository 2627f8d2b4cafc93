#include "suffusion/material/chang_hicher.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace suffusion::material
{
namespace
{
constexpr double degree = M_PI / 180.0;

/// P(m) with (σ m)_i = Σ_a P_ia σ_a for a Voigt stress, so that Pᵀ δ = sym(m ⊗ δ) with
/// engineering shears: one matrix carries the static hypothesis and its dual kinematics.
Eigen::Matrix<double, 3, 6> spread_matrix(const Vector3 &m)
{
  Eigen::Matrix<double, 3, 6> p = Eigen::Matrix<double, 3, 6>::Zero();
  p(0, 0) = m[0], p(0, 3) = m[1], p(0, 4) = m[2];
  p(1, 1) = m[1], p(1, 3) = m[0], p(1, 5) = m[2];
  p(2, 2) = m[2], p(2, 4) = m[0], p(2, 5) = m[1];
  return p;
}

const Vector6 voigt_identity = (Vector6() << 1, 1, 1, 0, 0, 0).finished();

// The hot path spells out P's products: P has two non-zeros per column, and a dense 3×6 product
// spent most of an update multiplying zeros.

/// σ m for a Voigt stress: P(m) σ.
inline Vector3 traction(const Vector6 &s, const Vector3 &m)
{
  return {s[0] * m[0] + s[3] * m[1] + s[4] * m[2], s[3] * m[0] + s[1] * m[1] + s[5] * m[2],
          s[4] * m[0] + s[5] * m[1] + s[2] * m[2]};
}

/// sym(m ⊗ x) with engineering shears: P(m)ᵀ x.
inline Vector6 symmetric_product(const Vector3 &m, const Vector3 &x)
{
  Vector6 v;
  v << m[0] * x[0], m[1] * x[1], m[2] * x[2], m[0] * x[1] + m[1] * x[0], m[0] * x[2] + m[2] * x[0],
    m[1] * x[2] + m[2] * x[1];
  return v;
}

/// J += u ⊗ v, column by column (Eigen's generic outer-product and small-GEMM paths cost more).
inline void add_outer(Matrix6 &jacobian, const Vector6 &u, const Vector6 &v)
{
  for (int j = 0; j < 6; ++j)
    jacobian.col(j) += v[j] * u;
}

/// Σ β P(m)ᵀ P(m) over planes, from M = Σ β m ⊗ m alone (the entries are quadratic in m).
Matrix6 spread_gram(const Matrix3 &M)
{
  Matrix6 g = Matrix6::Zero();
  g(0, 0) = M(0, 0), g(1, 1) = M(1, 1), g(2, 2) = M(2, 2);
  g(0, 3) = M(0, 1), g(0, 4) = M(0, 2), g(1, 3) = M(0, 1), g(1, 5) = M(1, 2), g(2, 4) = M(0, 2), g(2, 5) = M(1, 2);
  g(3, 3) = M(0, 0) + M(1, 1), g(4, 4) = M(0, 0) + M(2, 2), g(5, 5) = M(1, 1) + M(2, 2);
  g(3, 4) = M(1, 2), g(3, 5) = M(0, 2), g(4, 5) = M(0, 1);
  return g.selfadjointView<Eigen::Upper>();
}
}  // namespace

/// Everything one evaluation of the step equations produces.
struct ChangHicherLaw::StepContext
{
  const ChangHicherState *start = nullptr;
  double void_ratio = 0;   ///< e at the end of the step (known from the strain)
  double scale = 0;        ///< c = 1/((N/V) l) at the end
  double scale_start = 0;  ///< and at the start
  Vector6 target;          ///< ε(σ_n) + Δε: what the elastic–plastic strain of σ_{n+1} must equal
  /// Weights of the end direction t and ratio r in the step's flow direction: ½ and ½ (the
  /// trapezoidal rule) for a plane sheared at the start; 1 and ½ for one pressed but unsheared
  /// (r = 0 there, no direction yet); 1 and 1 for one that carried no force at all (0/0: from
  /// zero stress the exact path is radial and r is constant along it).
  std::array<double, max_planes> direction_weight, ratio_weight;
  std::array<double, max_planes> ratio_start;
  std::array<Vector3, max_planes> direction_start;
};

struct ChangHicherLaw::Evaluation
{
  double interlocking;                ///< tan Φ_p at the trial stress
  Vector6 residual;                   ///< ε(σ) − ε_n − Δε
  Matrix6 jacobian;                   ///< ∂residual/∂σ: the algorithmic compliance
  Vector6 residual_void_ratio;        ///< ∂residual/∂e at fixed σ, for the tangent
  std::array<double, max_planes> sliding;            ///< Δ^p at the trial stress
  std::array<Vector3, max_planes> plastic_increment; ///< dΔ g per plane
};

ChangHicherLaw::ChangHicherLaw(const ChangHicherParameters &parameters) : parameters_(parameters)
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
  tan_phi_mu_ = std::tan(parameters.phi_mu_deg * degree);
  tan_phi_0_ = std::tan(parameters.phi_0_deg * degree);

  elastic_compliance_unit_.setZero();
  for (std::size_t a = 0; a < rule.normals.size(); ++a)
  {
    Plane plane;
    plane.normal = rule.normals[a];
    plane.dual = fabric_inverse * plane.normal;
    plane.weight = rule.weights[a];
    plane.spread_normal = symmetric_product(plane.dual, plane.normal);
    const Eigen::Matrix<double, 3, 6> spread = spread_matrix(plane.dual);
    const Matrix3 contact_compliance =
      Matrix3::Identity() / tangential_stiffness_ +
      (1.0 / normal_stiffness_ - 1.0 / tangential_stiffness_) * plane.normal * plane.normal.transpose();
    elastic_compliance_unit_ +=
      plane.weight * spread.transpose() * contact_compliance * spread;
    planes_.push_back(plane);
  }
}

ChangHicherState ChangHicherLaw::initial_state(const Vector6 &stress, double void_ratio) const
{
  ChangHicherState state;
  state.stress = stress;
  state.void_ratio = void_ratio;
  state.eroded_fraction = 0;
  state.specific_volume = 1 + void_ratio;
  // Each plane starts on its hardening curve, as after a monotonic loading to this stress, so
  // that an anisotropic initial stress is not an instant jump of sliding in the first step. The
  // plastic displacements start at zero: only their increments enter the strain.
  const double c = force_scale(void_ratio);
  const double a = interlocking_friction(void_ratio, mean_stress(stress));
  for (int k = 0; k < n_planes(); ++k)
  {
    state.plastic_displacement[k].setZero();
    const Vector3 f = c * traction(stress, planes_[k].dual);
    const double fn = f.dot(planes_[k].normal);
    const double shear = (f - fn * planes_[k].normal).norm();
    const double r = fn > 0 ? shear / fn : 0.0;
    state.sliding[k] = r > 0 && r < a ? shear * a / (plastic_stiffness_ * (a - r)) : 0.0;
  }
  return state;
}

double ChangHicherLaw::force_scale(double e) const
{
  // c = 1/((N/V) l) with N/V = (N/V)_0 (1+e0) e0 / ((1+e) e) (seed Eq. 14), (N/V)_0 = ρ / l³.
  const double l = parameters_.branch_length, e0 = parameters_.e0;
  return l * l / parameters_.contact_density * (1 + e) * e / ((1 + e0) * e0);
}

double ChangHicherLaw::force_scale_log_derivative(double e) const
{
  return (1 + 2 * e) / ((1 + e) * e);
}

double ChangHicherLaw::critical_void_ratio(double mean_stress) const
{
  const double p = std::max(mean_stress, parameters_.p_floor);
  return parameters_.e_ref - parameters_.lambda * std::log10(p / parameters_.p_ref);
}

void ChangHicherLaw::interlocking(double e, double mean_stress, double &tan_phi_p,
                                  double &d_mean_stress, double &d_void_ratio) const
{
  // A critical void ratio at or below zero (p' beyond ~1e19 Pa for the seed card) has no meaning;
  // holding it at a tiny positive value keeps tan Φ_p finite and the derivatives consistent.
  const double e_c = std::max(critical_void_ratio(mean_stress), 1e-6);
  const double m = parameters_.m;
  tan_phi_p = std::pow(e_c / e, m) * tan_phi_mu_;
  d_void_ratio = -m * tan_phi_p / e;
  d_mean_stress = mean_stress > parameters_.p_floor && e_c > 1e-6
                    ? -m * tan_phi_p / e_c * parameters_.lambda / (mean_stress * std::log(10.0))
                    : 0.0;
}

double ChangHicherLaw::interlocking_friction(double e, double mean_stress) const
{
  double tan_phi_p, unused_p, unused_e;
  interlocking(e, mean_stress, tan_phi_p, unused_p, unused_e);
  return tan_phi_p;
}

Matrix6 ChangHicherLaw::elastic_tangent(double e) const
{
  return (force_scale(e) / parameters_.branch_length * elastic_compliance_unit_).inverse();
}

double ChangHicherLaw::max_mobilised_ratio(const ChangHicherState &state) const
{
  const double c = force_scale(state.void_ratio);
  const double a = interlocking_friction(state.void_ratio, mean_stress(state.stress));
  double largest = 0;
  for (const Plane &plane : planes_)
  {
    const Vector3 f = c * traction(state.stress, plane.dual);
    const double fn = f.dot(plane.normal);
    const double t = (f - fn * plane.normal).norm();
    if (t > 0)
      largest = std::max(largest, fn > 0 ? t / fn / a : HUGE_VAL);
  }
  return largest;
}

void ChangHicherLaw::prepare_step(const ChangHicherState &start, const Vector6 &strain_increment,
                                  double void_ratio_end, StepContext &step) const
{
  const double l = parameters_.branch_length;
  step.start = &start;
  step.void_ratio = void_ratio_end;
  step.scale = force_scale(void_ratio_end);
  step.scale_start = force_scale(start.void_ratio);
  step.target = (step.scale_start / l) * (elastic_compliance_unit_ * start.stress) + strain_increment;
  for (int k = 0; k < n_planes(); ++k)
  {
    const Plane &plane = planes_[k];
    const Vector3 f = step.scale_start * traction(start.stress, plane.dual);
    const double fn = f.dot(plane.normal);
    const Vector3 fs = f - fn * plane.normal;
    // Round-off leaves a shear of ~1e-16 |f| on planes that carry none; its direction is noise,
    // and averaging it into the flow direction would break the symmetry of the response.
    const double shear = fs.norm();
    const bool sheared = shear > 1e-12 * f.norm() && fn > 0;
    const bool loaded = fn > 1e-12 * step.scale_start * parameters_.p_floor;
    step.direction_weight[k] = sheared ? 0.5 : 1.0;
    step.ratio_weight[k] = loaded ? 0.5 : 1.0;
    step.ratio_start[k] = sheared ? shear / fn : 0.0;
    step.direction_start[k] = sheared ? Vector3(fs / shear) : Vector3::Zero();
  }
}

bool ChangHicherLaw::evaluate(const Vector6 &stress, const StepContext &step, bool first_iteration,
                              bool want_jacobian, Evaluation &out) const
{
  const ChangHicherState &start = *step.start;
  const double l = parameters_.branch_length;
  const double c = step.scale;
  double a, da_dp, da_de;
  interlocking(step.void_ratio, mean_stress(stress), a, da_dp, da_de);
  const double log_derivative = force_scale_log_derivative(step.void_ratio);

  // Elastic part: linear contacts make it one precomputed matrix for all planes.
  Vector6 strain = (c / l) * (elastic_compliance_unit_ * stress);
  if (want_jacobian)
  {
    out.jacobian = (c / l) * elastic_compliance_unit_;
    out.residual_void_ratio = log_derivative * strain;
  }
  Vector6 friction_coupling = Vector6::Zero();  // Σ (w/l) ∂Δ/∂a Pᵀ g: how tan Φ_p(p') couples in
  out.interlocking = a;

  Matrix3 sliding_gram = Matrix3::Zero();  // Σ β m ⊗ m of the planes' (I − n⊗n) terms

  for (int k = 0; k < n_planes(); ++k)
  {
    const Plane &plane = planes_[k];
    const Vector3 &n = plane.normal;
    const Vector3 &m = plane.dual;
    const Vector3 f = c * traction(stress, m);
    const double fn = f.dot(n);
    const Vector3 fs = f - fn * n;
    const double shear = fs.norm();
    const double sliding_start = start.sliding[k];
    out.sliding[k] = sliding_start;
    out.plastic_increment[k].setZero();

    // No tension, and a plane can carry shear only while it is pressed: a plane with f_n ≤ 0 and
    // any shear, or f_n < 0, is outside the admissible set (its neighbours must carry its share).
    if (fn < 0 || (shear > 0 && !(fn > 0)))
      return false;
    if (shear == 0)
      continue;  // r = 0: the hyperbola asks for no sliding
    // Reciprocals once: divisions were a large share of an update.
    const double inverse_normal = 1.0 / fn;
    const double r = shear * inverse_normal;
    if (!(r < a))
      return false;  // beyond the asymptote: the plane slides freely, no equilibrium
    const double inverse_gap = 1.0 / (a - r);
    const double required = shear * a * inverse_plastic_stiffness_ * inverse_gap;  // inverse of Eq. 10
    const double increment = required - sliding_start;
    // On the first iteration a plane that sits on its hardening curve is taken as loading, so
    // that the first Newton step is a tangent predictor instead of an elastic overshoot.
    const bool loading = increment > 0;
    const bool on_curve = first_iteration && sliding_start > 0 && increment > -1e-10 * sliding_start;
    if (!loading && !on_curve)
      continue;

    // Eq. 11 integrated by the trapezoidal rule over the step: the mean of the start and end
    // flow directions (second order; the hyperbola itself is exact, so only this has an error).
    const double inverse_shear = 1.0 / shear;
    const Vector3 t = fs * inverse_shear;
    const double alpha_t = step.direction_weight[k], alpha_r = step.ratio_weight[k];
    const Vector3 flow = alpha_t * t + (1 - alpha_t) * step.direction_start[k] +
                         (tan_phi_0_ - alpha_r * r - (1 - alpha_r) * step.ratio_start[k]) * n;
    const double d_sliding = std::max(increment, 0.0);
    const Vector6 spread_flow = symmetric_product(m, flow);
    if (loading)
    {
      out.sliding[k] = required;
      out.plastic_increment[k] = d_sliding * flow;
      strain += (plane.weight / l) * d_sliding * spread_flow;
    }
    if (!want_jacobian)
      continue;

    // dδ/df = g ⊗ ∂Δ/∂f + dΔ ∂g/∂f, with ∂g/∂f = α_t (I − n⊗n − t⊗t)/T − α_r n ⊗ ∂r/∂f; each
    // outer product u ⊗ v maps to Pᵀu ⊗ Pᵀv in Voigt space.
    const double hyperbola_slope = inverse_plastic_stiffness_ * inverse_gap;  // 1/(k_p (a − r))
    const Vector3 ratio_gradient = (t - r * n) * inverse_normal;              // ∂r/∂f
    const Vector3 d_sliding_d_force =
      (a * a * fn * hyperbola_slope * inverse_gap) * ratio_gradient + (r * a * hyperbola_slope) * n;
    const double d_sliding_d_friction = -shear * r * hyperbola_slope * inverse_gap;
    const double scale = plane.weight * c / l;
    add_outer(out.jacobian, scale * spread_flow, symmetric_product(m, d_sliding_d_force));
    if (d_sliding > 0)
    {
      const double beta = scale * d_sliding * alpha_t * inverse_shear;
      sliding_gram.noalias() += beta * m * m.transpose();
      const Vector6 spread_t = symmetric_product(m, t);
      add_outer(out.jacobian, -beta * spread_t, spread_t);
      add_outer(out.jacobian, -plane.spread_normal,
                beta * plane.spread_normal + (scale * d_sliding * alpha_r) * symmetric_product(m, ratio_gradient));
    }
    friction_coupling += (plane.weight / l) * d_sliding_d_friction * spread_flow;
    out.residual_void_ratio += (plane.weight / l) *
                               (log_derivative * required + d_sliding_d_friction * da_de) * spread_flow;
  }
  out.residual = strain - step.target;
  if (want_jacobian)
  {
    out.jacobian += spread_gram(sliding_gram);
    out.jacobian += friction_coupling * ((da_dp / 3.0) * voigt_identity).transpose();
  }
  return true;
}

Vector6 ChangHicherLaw::flow_integration_error(const Vector6 &stress, const StepContext &step,
                                               const Evaluation &evaluation) const
{
  // The one-interval trapezoid A1 against the two-interval one A2 along the straight stress path
  // from σ_n to σ_{n+1}: the sliding at its middle is exact (closed form), the direction is
  // evaluated there, and (4/3)(A1 − A2) estimates A1's error (Richardson, second order).
  const ChangHicherState &start = *step.start;
  const double l = parameters_.branch_length;
  const Vector6 middle = 0.5 * (start.stress + stress);
  const double c_middle = 0.5 * (step.scale_start + step.scale);
  const double a_middle = interlocking_friction(0.5 * (start.void_ratio + step.void_ratio), mean_stress(middle));
  Vector6 error = Vector6::Zero();
  for (int k = 0; k < n_planes(); ++k)
  {
    const double d_sliding = evaluation.sliding[k] - start.sliding[k];
    if (!(d_sliding > 0))
      continue;
    const Plane &plane = planes_[k];
    const Vector3 &n = plane.normal;
    const auto flow_at = [&](double scale, const Vector6 &s, double &sliding, double a) {
      const Vector3 f = scale * traction(s, plane.dual);
      const double fn = f.dot(n);
      const Vector3 fs = f - fn * n;
      const double shear = fs.norm();
      const double r = fn > 0 ? shear / fn : 0.0;
      sliding = r < a ? shear * a / (plastic_stiffness_ * (a - r)) : HUGE_VAL;
      return shear > 0 ? Vector3(fs / shear + (tan_phi_0_ - r) * n) : Vector3(tan_phi_0_ * n);
    };
    double sliding_middle, unused;
    const Vector3 flow_end = flow_at(step.scale, stress, unused, evaluation.interlocking);
    const Vector3 flow_middle = flow_at(c_middle, middle, sliding_middle, a_middle);
    // The start direction as the step's rule sees it (see StepContext).
    const Vector3 flow_start = 2 * evaluation.plastic_increment[k] / d_sliding - flow_end;
    sliding_middle = std::clamp(sliding_middle, start.sliding[k], evaluation.sliding[k]);
    const double first = sliding_middle - start.sliding[k], second = evaluation.sliding[k] - sliding_middle;
    const Vector3 one_interval = evaluation.plastic_increment[k];
    const Vector3 two_intervals = 0.5 * (flow_start + flow_middle) * first + 0.5 * (flow_middle + flow_end) * second;
    error += (plane.weight / l) * (4.0 / 3.0) * symmetric_product(plane.dual, one_interval - two_intervals);
  }
  return error;
}

bool ChangHicherLaw::solve_stress(const StepContext &context, double tolerance, Vector6 &stress,
                                  Evaluation &evaluation, Eigen::PartialPivLU<Matrix6> &lu,
                                  int &iterations) const
{
  if (!evaluate(stress, context, true, true, evaluation))
    return false;
  Evaluation trial;
  constexpr int max_iterations = 30;
  const double final_correction = std::sqrt(tolerance);  // its square is the tolerance
  for (iterations = 1; iterations <= max_iterations; ++iterations)
  {
    lu.compute(evaluation.jacobian);
    const Vector6 correction = -lu.solve(evaluation.residual);
    if (!correction.allFinite())
      return false;
    const double size = correction.cwiseAbs().maxCoeff() / std::max(stress.cwiseAbs().maxCoeff(), parameters_.p_floor);
    if (size <= tolerance)
      return true;
    if (size <= final_correction)
    {
      // Newton converges quadratically: after a correction this small the error is of its
      // square, far below the tolerance. Apply it and refresh the state without a Jacobian; the
      // one at the previous iterate serves the tangent (relative error of the correction's size).
      if (evaluate(stress + correction, context, false, false, trial))
      {
        stress += correction;
        evaluation.residual = trial.residual;
        evaluation.interlocking = trial.interlocking;
        evaluation.sliding = trial.sliding;
        evaluation.plastic_increment = trial.plastic_increment;
        return true;
      }
    }
    // Backtrack to stay inside the admissible set (every plane below its asymptote) and to make
    // the residual decrease.
    const double residual_norm = evaluation.residual.norm();
    double step = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 30; ++halving)
    {
      if (evaluate(stress + step * correction, context, false, true, trial) &&
          (trial.residual.norm() < (1 - 1e-4 * step) * residual_norm || halving >= 6))
      {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted)
      return false;
    stress += step * correction;
    std::swap(evaluation, trial);
  }
  return false;
}

IntegrationReport ChangHicherLaw::integrate(const ChangHicherState &start,
                                            const Vector6 &strain_increment,
                                            double eroded_fraction_end, ChangHicherState &end,
                                            Matrix6 *tangent,
                                            const IntegrationOptions &options) const
{
  IntegrationReport report;
  const double tolerance = options.tolerance > 0 ? options.tolerance : parameters_.tolerance;
  if (!strain_increment.allFinite() || !(eroded_fraction_end >= 0 && eroded_fraction_end < 1))
  {
    report.status = IntegrationStatus::failed;
    return report;
  }

  // The end void ratio follows from the strain and fe alone (exact solid-volume bookkeeping).
  const double specific_volume = start.specific_volume * std::exp(-volumetric_strain(strain_increment));
  const double e = specific_volume / (1 - eroded_fraction_end) - 1;
  if (!(e > 1e-3))
  {
    // A strain that closes every void is far outside the range of the law: shrink the step.
    report.status = IntegrationStatus::needs_smaller_step;
    report.suggested_step_factor = 0.25;
    return report;
  }
  const double l = parameters_.branch_length;
  StepContext context;
  prepare_step(start, strain_increment, e, context);
  const double newton_tolerance = std::min(1e-10, 1e-3 * tolerance);

  Evaluation evaluation;
  Vector6 stress = start.stress;
  Eigen::PartialPivLU<Matrix6> lu;
  bool converged = solve_stress(context, newton_tolerance, stress, evaluation, lu,
                                report.newton_iterations);
  const double volume_strain = volumetric_strain(strain_increment);
  if (!converged && volume_strain > 0)
  {
    // From (near) zero stress every point of the ray towards an inadmissible elastic trial is
    // inadmissible too (the law is homogeneous in σ), so the line search cannot help. An
    // isotropic compression of the start is admissible and a better start for Newton.
    const double bulk = l * normal_stiffness_ / (9.0 * context.scale);
    stress = start.stress + bulk * volume_strain * voigt_identity;
    int more = 0;
    converged = solve_stress(context, newton_tolerance, stress, evaluation, lu, more);
    report.newton_iterations += more;
  }

  if (!converged)
  {
    // An increment that pulls the grains apart: the elastic estimate of the end mean stress
    // (volumetric response of linear contacts, ε_v = 9 p c / (l k_n)) falls to zero or below.
    const double mean_end = (mean_stress(start.stress) * context.scale_start +
                             volume_strain * l * normal_stiffness_ / 9.0) / context.scale;
    if (mean_end <= 0)
    {
      end = start;
      end.stress.setZero();
      end.void_ratio = e;
      end.eroded_fraction = eroded_fraction_end;
      end.specific_volume = specific_volume;
      if (tangent)
        *tangent = 1e-3 * elastic_tangent(e);
      report.tension_cutoff = true;
      return report;
    }
    report.status = IntegrationStatus::needs_smaller_step;
    report.suggested_step_factor = 0.25;
    return report;
  }

  // Error control on the integration of the flow direction.
  const Vector6 error_stress = lu.solve(flow_integration_error(stress, context, evaluation));
  report.error_estimate = error_stress.cwiseAbs().maxCoeff() /
                          std::max(stress.cwiseAbs().maxCoeff(), parameters_.p_floor);
  if (report.error_estimate > tolerance)
  {
    report.status = IntegrationStatus::needs_smaller_step;
    report.suggested_step_factor = std::clamp(0.9 * std::cbrt(tolerance / report.error_estimate), 0.1, 0.9);
    return report;
  }

  end.stress = stress;
  end.void_ratio = e;
  end.eroded_fraction = eroded_fraction_end;
  end.specific_volume = specific_volume;
  const int n = n_planes();
  for (int k = 0; k < n; ++k)
  {
    end.sliding[k] = evaluation.sliding[k];
    end.plastic_displacement[k] = start.plastic_displacement[k] + evaluation.plastic_increment[k];
  }
  if (tangent && options.want_tangent)
    *tangent = lu.solve(Matrix6::Identity() +
                        (1 + e) * evaluation.residual_void_ratio * voigt_identity.transpose());
  return report;
}

IntegrationReport ChangHicherLaw::integrate_forward_euler(const ChangHicherState &start,
                                                          const Vector6 &strain_increment,
                                                          double eroded_fraction_end, int substeps,
                                                          ChangHicherState &end) const
{
  IntegrationReport report;
  ChangHicherState current = start;
  const Vector6 increment = strain_increment / substeps;
  StepContext context;
  Evaluation evaluation;
  for (int k = 0; k < substeps; ++k)
  {
    const double fe = start.eroded_fraction + (eroded_fraction_end - start.eroded_fraction) * (k + 1) / substeps;
    const double specific_volume = current.specific_volume * std::exp(-volumetric_strain(increment));
    const double e = specific_volume / (1 - fe) - 1;
    // The continuum tangent at the start of the sub-step, at its own void ratio (planes on their
    // curve taken as loading).
    prepare_step(current, Vector6::Zero(), current.void_ratio, context);
    if (!evaluate(current.stress, context, true, true, evaluation))
    {
      report.status = IntegrationStatus::failed;
      return report;
    }
    const Eigen::PartialPivLU<Matrix6> lu(evaluation.jacobian);
    const Vector6 stress = current.stress +
                           lu.solve(Matrix6::Identity() + (1 + current.void_ratio) * evaluation.residual_void_ratio *
                                                            voigt_identity.transpose()) * increment;
    // The history follows the explicit stress (the sliding is a function of it).
    prepare_step(current, increment, e, context);
    if (!evaluate(stress, context, false, false, evaluation))
    {
      report.status = IntegrationStatus::failed;
      return report;
    }
    current.stress = stress;
    current.void_ratio = e;
    current.eroded_fraction = fe;
    current.specific_volume = specific_volume;
    for (int p = 0; p < n_planes(); ++p)
    {
      current.sliding[p] = evaluation.sliding[p];
      current.plastic_displacement[p] += evaluation.plastic_increment[p];
    }
  }
  report.substeps = substeps;
  end = current;
  return report;
}

IntegrationReport ChangHicherLaw::integrate_substepped(const ChangHicherState &start,
                                                       const Vector6 &strain_increment,
                                                       double eroded_fraction_end,
                                                       ChangHicherState &end, Matrix6 *tangent,
                                                       const IntegrationOptions &options) const
{
  IntegrationReport total;
  total.substeps = 0;
  const double tolerance = options.tolerance > 0 ? options.tolerance : parameters_.tolerance;
  const double smallest = 1.0 / std::max(options.max_substeps, 1);
  ChangHicherState current = start, next;
  double done = 0, fraction = 1;
  while (done < 1)
  {
    fraction = std::min(fraction, 1 - done);
    const double fe = start.eroded_fraction +
                      (eroded_fraction_end - start.eroded_fraction) * (done + fraction == 1 ? 1 : done + fraction);
    const IntegrationReport step =
      integrate(current, fraction * strain_increment, fe, next, tangent, options);
    total.newton_iterations += step.newton_iterations;
    if (step.status == IntegrationStatus::ok)
    {
      current = next;
      done = (done + fraction >= 1 - 1e-14) ? 1 : done + fraction;
      ++total.substeps;
      total.error_estimate = step.error_estimate;
      total.tension_cutoff = total.tension_cutoff || step.tension_cutoff;
      const double grow = step.error_estimate > 0 ? 0.9 * std::cbrt(tolerance / step.error_estimate) : 2.0;
      fraction *= std::clamp(grow, 0.2, 2.0);
      continue;
    }
    if (step.status == IntegrationStatus::failed)
    {
      total.status = IntegrationStatus::failed;
      return total;
    }
    fraction *= step.suggested_step_factor;
    if (fraction < smallest)
    {
      total.status = IntegrationStatus::failed;
      return total;
    }
  }
  end = current;
  return total;
}
}  // namespace suffusion::material
