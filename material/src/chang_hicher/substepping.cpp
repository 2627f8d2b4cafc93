// Error-controlled sub-steps of an increment, and the chain rule through them that makes the
// whole increment's consistent tangent.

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

void ChangHicherIntegrator::propagate_sensitivity(const StepContext &step, const Evaluation &evaluation,
                                           const Eigen::PartialPivLU<Matrix6> &lu, const Vector6 &stress,
                                           const SubstepChain &chain) const
{
  const IncrementSensitivity &start = *chain.start;
  IncrementSensitivity &end = *chain.end;
  const double fraction = chain.fraction;
  // J dσ + ∂R/∂e de + ∂R/∂σ_n dσ_n + ∂R/∂Δ_n dΔ_n + ∂R/∂e_n de_n = fraction dΔε, and on the
  // planes that slid in the step Δ = Δ(σ, e) of the hyperbola; the others keep Δ_n.
  const ChangHicherPointState &state = *step.start;
  const double l = parameters_.branch_length, c = step.scale, c_start = step.scale_start;
  const int lanes = lane_count_;
  const PlaneVectors &n = columns_.normal, &m = columns_.dual;
  end.void_ratio = void_ratio_sensitivity(start.void_ratio, state.void_ratio, step.void_ratio, fraction);
  Matrix6 right_hand_side = -evaluation.residual_void_ratio * end.void_ratio;
  right_hand_side.diagonal().array() += fraction;

  // The end's forces serve the Hertz–Mindlin start terms and the planes' sensitivity, which the
  // last sub-step skips.
  const LocalForces end_forces = hertz_mindlin_ || chain.sliding_needed ? local_forces(c, stress) : LocalForces{};
  // The start's terms; none on an increment's first sub-step, whose start does not move.
  if (chain.start_moves)
  {
    const LocalForces start_forces = local_forces(c_start, state.stress);
    NormalCompliance start_normal, end_normal;
    if (hertz_mindlin_)
    {
      hertz_mindlin_normal(start_forces.normal, lanes, start_normal);
      hertz_mindlin_normal(end_forces.normal, lanes, end_normal);
    }
    Eigen::Array<double, padded_planes, 9> start_compliance;  // (w c_n/l) ∂δ/∂f_n, M_ij in column 3i + j
    PlaneVectors start_scale_response;                         // (w/l) (∂δ/∂f_n) f_n (Hertz–Mindlin)
    PlaneVectors sliding_start_flow = PlaneVectors::Zero();    // −(w/l) g on the planes that slid
    start_compliance.topRows(lanes).setZero();
    for (int k = 0; k < lanes; ++k)
    {
      const double d_sliding = evaluation.sliding[k] - step.sliding_start[k];  // > 0 where it slid
      if (!(d_sliding > 0) && !hertz_mindlin_)
        continue;  // neither g nor its start share enters the residual: no start term
      const double n_k[3] = {n(k, 0), n(k, 1), n(k, 2)};
      const double weight_over_length = columns_.weight[k] / l;
      // The step's flow direction g, as in evaluate: only dΔ = Δ(σ, e) − Δ_n sees Δ_n.
      for (int i = 0; i < 3; ++i)
        sliding_start_flow(k, i) = (d_sliding > 0 ? -weight_over_length : 0.0) *
                                   (step.direction_weight[k] * evaluation.direction(k, i) -
                                    step.ratio_weight[k] * evaluation.ratio[k] * n_k[i] + step.flow_start(k, i));
      // The start's share of g, (1 − α_t) t_n − (1 − α_r) r_n n, moves with the start force as
      // ∂t/∂f = (I − n⊗n − t⊗t)/T and ∂r/∂f = (t − r n)/f_n; it is of degree zero in f_n, so
      // the start's force scale c_n does not move it.
      const double normal_force = start_forces.normal[k], shear = start_forces.shear[k];
      const bool sheared =
        (shear * shear > 1e-24 * (normal_force * normal_force + shear * shear)) & (normal_force > 0);
      const double inverse_shear = 1.0 / (sheared ? shear : 1.0), inverse_normal = 1.0 / (sheared ? normal_force : 1.0);
      const double ratio = shear * inverse_normal;
      const double t_n[3] = {start_forces.shear_force(k, 0) * inverse_shear,
                             start_forces.shear_force(k, 1) * inverse_shear,
                             start_forces.shear_force(k, 2) * inverse_shear};
      const double scale = columns_.weight[k] * c_start / l;
      const double beta = sheared ? scale * d_sliding * (1 - step.direction_weight[k]) * inverse_shear : 0.0;
      const double gamma = sheared ? scale * d_sliding * (1 - step.ratio_weight[k]) * inverse_normal : 0.0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          start_compliance(k, 3 * i + j) = beta * ((i == j ? 1.0 : 0.0) - n_k[i] * n_k[j] - t_n[i] * t_n[j]) -
                                           gamma * n_k[i] * (t_n[j] - ratio * n_k[j]);
      if (hertz_mindlin_)
      {
        // The elastic increment s̄ (f_t − f_t,n) + (∫df_n/k_n − its start) n, s̄ the mean of the start
        // and end shear compliances: ∂/∂f_n = ½ d(1/k_t)/df_n (f_t − f_t,n) ⊗ n − s̄ (I − n⊗n) − n⊗n/k_n.
        const double half_shear_slope = 0.5 * start_normal.slope[k] / parameters_.kt_over_kn;
        const double mean_shear =
          0.5 * (step.shear_compliance_start[k] + end_normal.compliance[k] / parameters_.kt_over_kn);
        for (int i = 0; i < 3; ++i)
        {
          const double shear_change = end_forces.shear_force(k, i) - start_forces.shear_force(k, i);
          for (int j = 0; j < 3; ++j)
            start_compliance(k, 3 * i + j) +=
              scale * (half_shear_slope * shear_change * n_k[j] -
                       mean_shear * ((i == j ? 1.0 : 0.0) - n_k[i] * n_k[j]) - start_normal.compliance[k] * n_k[i] * n_k[j]);
          start_scale_response(k, i) =
            weight_over_length * (half_shear_slope * shear_change * normal_force - mean_shear * start_forces.shear_force(k, i) -
                                  start_normal.compliance[k] * normal_force * n_k[i]);
        }
      }
    }
    Matrix6 start_jacobian = hertz_mindlin_ ? Matrix6::Zero() : Matrix6(-(c_start / l) * elastic_compliance_unit_);
    add_spread_moments(start_jacobian, plane_sums(columns_.dual_products, start_compliance, lanes));
    // The start's c_n scales its forces: the target's elastic strain (linear contacts) or the
    // start terms of the elastic increment (Hertz–Mindlin).
    const Vector6 start_void_ratio_response =
      force_scale_log_derivative(state.void_ratio) *
      (hertz_mindlin_ ? spread_sum(m, start_scale_response, lanes)
                      : Vector6(-(c_start / l) * (elastic_compliance_unit_ * state.stress)));
    right_hand_side -= start_jacobian * start.stress +
                       plane_sums(Eigen::Array<double, padded_planes, 6>(symmetric_products(m, sliding_start_flow)),
                                  start.sliding, lanes) +
                       start_void_ratio_response * start.void_ratio;
  }
  for (int column = 0; column < 6; ++column)
    end.stress.col(column) = lu.solve(right_hand_side.col(column));
  if (!chain.sliding_needed)
    return;

  // On a plane that slid, Δ = T tanΦ_p / (k_p (tanΦ_p − r)) at the end (see evaluate), and
  // dΔ = c Pᵀ∂Δ/∂f dσ + ∂Δ/∂tanΦ_p (∂tanΦ_p/∂p' dp' + ∂tanΦ_p/∂e de) + ∂Δ/∂c dc.
  double a, da_dp, da_de;
  interlocking(step.void_ratio, mean_stress(stress), step.tan_phi_mu, a, da_dp, da_de);
  const double log_derivative = force_scale_log_derivative(step.void_ratio);
  const Eigen::Matrix<double, 1, 6> mean_stress_row = end.stress.topRows<3>().colwise().sum() / 3.0;
  end.sliding = start.sliding;
  for (int k = 0; k < lanes; ++k)
  {
    if (!(evaluation.sliding[k] > step.sliding_start[k]))
      continue;
    const double normal_force = end_forces.normal[k], shear = end_forces.shear[k], r = evaluation.ratio[k];
    const double gap_inverse = 1.0 / (a - r), hyperbola_slope = inverse_plastic_stiffness_ * gap_inverse;
    const double slope_ratio = a * a * normal_force * hyperbola_slope * gap_inverse;
    const double slope_normal = r * a * hyperbola_slope;
    const double d_friction = -shear * r * hyperbola_slope * gap_inverse;
    double g[3];  // c ∂Δ/∂f
    for (int j = 0; j < 3; ++j)
      g[j] = c * (slope_ratio * (evaluation.direction(k, j) - r * n(k, j)) / normal_force + slope_normal * n(k, j));
    // c Pᵀ ∂Δ/∂f = sym(m ⊗ c ∂Δ/∂f) with engineering shears.
    const Eigen::Matrix<double, 1, 6> stress_gradient{m(k, 0) * g[0], m(k, 1) * g[1], m(k, 2) * g[2],
                                                      m(k, 0) * g[1] + m(k, 1) * g[0], m(k, 0) * g[2] + m(k, 2) * g[0],
                                                      m(k, 1) * g[2] + m(k, 2) * g[1]};
    end.sliding.row(k) = (stress_gradient * end.stress + d_friction * da_dp * mean_stress_row +
                          (log_derivative * evaluation.sliding[k] + d_friction * da_de) * end.void_ratio)
                           .array();
  }
}

IntegrationReport ChangHicherIntegrator::integrate_substepped(const ChangHicherPointState &start,
                                                       const Vector6 &strain_increment,
                                                       double eroded_fraction_end,
                                                       ChangHicherPointState &end, Matrix6 *tangent,
                                                       const IntegrationOptions &options) const
{
  const double tolerance = options.tolerance > 0 ? options.tolerance : parameters_.tolerance;
  const double smallest = 1.0 / std::max(options.max_substeps, 1);
  IntegrationReport total;
  total.substeps = 0;
  double done = 0, fraction = 1;
  // The last step's error coefficient predicts this increment's error. Where it exceeds the
  // tolerance the sub-steps start at once, at the size the prediction asks for but not below a
  // tenth (the coefficient is the last step's, and the adaptive loop refines from there).
  const double strain_size = strain_increment.norm();
  const double predicted_error = start.error_coefficient * strain_size * strain_size * strain_size;
  if (predicted_error > tolerance)
    fraction = std::clamp(0.9 * std::sqrt(tolerance / predicted_error), std::max(0.1, smallest), 1.0);
  else
  {
    // Most increments need no sub-step: the whole one is tried straight into `end`, which
    // spares the copies of the state (2 kB) that sub-stepping needs.
    const IntegrationReport whole = integrate(start, strain_increment, eroded_fraction_end, end, tangent, options);
    if (whole.status != IntegrationStatus::needs_smaller_step)
    {
      IntegrationReport report = whole;
      report.substeps = whole.status == IntegrationStatus::ok ? 1 : 0;
      return report;
    }
    total.newton_iterations = whole.newton_iterations;
    fraction = whole.suggested_step_factor;
    if (fraction < smallest)
    {
      total.status = IntegrationStatus::failed;
      return total;
    }
  }
  // fe and the frictions move from the start's to the end's over the sub-steps.
  const Frictions start_frictions = frictions_of(start);
  ChangHicherPointState current = start, next;
  // With a tangent asked for, the chain rule runs through the sub-steps, from the current
  // state's sensitivity to Δε to the next's.
  IncrementSensitivity sensitivity[2];
  IncrementSensitivity *current_sensitivity = &sensitivity[0], *next_sensitivity = &sensitivity[1];
  bool opened_last = false;  // the last sub-step opened the point: its tangent is the opened one
  bool after_refusal = false;  // the last attempt was refused: the next accepted one does not grow
  while (done < 1)
  {
    fraction = std::min(fraction, 1 - done);
    const double reached = done + fraction == 1 ? 1 : done + fraction;
    const double fe = start.eroded_fraction + (eroded_fraction_end - start.eroded_fraction) * reached;
    const Frictions frictions{
      start_frictions.interparticle + (tan_phi_mu_ - start_frictions.interparticle) * reached,
      start_frictions.dilatancy + (tan_phi_0_ - start_frictions.dilatancy) * reached};
    // Error per unit step: each sub-step may err by its share of the tolerance, so that the
    // errors of many sub-steps add up to the tolerance, not to a multiple of it.
    IntegrationOptions share = options;
    share.tolerance = tolerance * fraction;
    const bool last = done + fraction >= 1 - 1e-14;
    const SubstepChain chain{fraction, done > 0, !last, current_sensitivity, next_sensitivity};
    const IntegrationReport step =
      integrate_step(current, fraction * strain_increment, fe, frictions, next, tangent, share,
                     tangent ? &chain : nullptr);
    total.newton_iterations += step.newton_iterations;
    if (step.status == IntegrationStatus::ok)
    {
      current = next;
      std::swap(current_sensitivity, next_sensitivity);
      opened_last = step.tension_cutoff;
      done = last ? 1 : done + fraction;
      ++total.substeps;
      total.error_estimate = step.error_estimate;
      total.tension_cutoff = total.tension_cutoff || step.tension_cutoff;
      // Local error ∝ h³ against an allowance ∝ h: the step scales with the square root. Right
      // after a refusal it does not grow (Sloan et al. 2001): where the local Newton cycles the
      // size that converges is barely below the one refused, and a refusal costs the iterations
      // of several accepted sub-steps.
      const double grow = step.error_estimate > 0 ? 0.9 * std::sqrt(share.tolerance / step.error_estimate) : 2.0;
      fraction *= std::clamp(grow, 0.2, after_refusal ? 1.0 : 2.0);
      after_refusal = false;
      continue;
    }
    if (step.status == IntegrationStatus::failed)
    {
      total.status = IntegrationStatus::failed;
      return total;
    }
    fraction *= step.suggested_step_factor;
    after_refusal = true;
    if (fraction < smallest)
    {
      total.status = IntegrationStatus::failed;
      return total;
    }
  }
  end = current;
  if (tangent && !opened_last)
  {
    *tangent = current_sensitivity->stress;
    end.tangent = current_sensitivity->stress;  // the whole increment's, the better predictor of the next
  }
  return total;
}
}  // namespace suffusion::material
