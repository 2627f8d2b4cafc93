// The step equations of the implicit scheme: what a step needs of its start, the residual
// ε(σ) − ε_n − Δε with its Jacobian at a trial stress, and the flow integration's error estimate.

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

void ChangHicherIntegrator::prepare_step(const ChangHicherPointState &start, const Vector6 &strain_increment,
                                  double void_ratio_end, const Frictions &frictions, StepContext &step) const
{
  step.tan_phi_mu = frictions.interparticle;
  step.tan_phi_0 = frictions.dilatancy;
  const double l = parameters_.branch_length;
  step.start = &start;
  step.void_ratio = void_ratio_end;
  step.scale = force_scale(void_ratio_end);
  step.scale_start = force_scale(start.void_ratio);
  const LocalForces forces = local_forces(step.scale_start, start.stress);
  // With linear contacts the residual compares whole elastic strains, ε^e(σ) − ε^e(σ_n); with
  // Hertz–Mindlin ones (whose shear response is hypoelastic) it sums the step's increments.
  step.target = strain_increment;
  const int lanes = lane_count_;
  if (hertz_mindlin_)
  {
    NormalCompliance normal;
    hertz_mindlin_normal(forces.normal, lanes, normal);
    step.shear_force_start.topRows(lanes) = forces.shear_force.topRows(lanes);
    step.normal_displacement_start.head(lanes) = normal.displacement.head(lanes);
    step.shear_compliance_start.head(lanes) = normal.compliance.head(lanes) / parameters_.kt_over_kn;
  }
  else
    step.target += (step.scale_start / l) * (elastic_compliance_unit_ * start.stress);
  // Round-off leaves a shear of ~1e-16 |f| on planes that carry none; its direction is noise,
  // and averaging it into the flow direction would break the symmetry of the response. The
  // normals are unit vectors, so |f|² = f_n² + T².
  const PlaneVectors &n = columns_.normal;
  const double loaded_force = 1e-12 * step.scale_start * parameters_.p_floor;
  PlaneArray direction_weight, ratio_weight;
  PlaneVectors flow_start;
  for (int k = 0; k < lanes; ++k)
  {
    const double fn = forces.normal[k], shear = forces.shear[k];
    const bool sheared = (shear * shear > 1e-24 * (fn * fn + shear * shear)) & (fn > 0);
    const bool loaded = fn > loaded_force;
    const double start_share_direction = sheared ? 0.5 : 0.0, start_share_ratio = loaded ? 0.5 : 0.0;
    direction_weight[k] = 1.0 - start_share_direction;
    ratio_weight[k] = 1.0 - start_share_ratio;
    const double ratio_start = (sheared ? shear : 0.0) / (sheared ? fn : 1.0);
    const double start_direction_share = (sheared ? 0.5 : 0.0) / (sheared ? shear : 1.0);  // (1 − α_t) / T
    const double normal_share = step.tan_phi_0 - start_share_ratio * ratio_start;
    flow_start(k, 0) = start_direction_share * forces.shear_force(k, 0) + normal_share * n(k, 0);
    flow_start(k, 1) = start_direction_share * forces.shear_force(k, 1) + normal_share * n(k, 1);
    flow_start(k, 2) = start_direction_share * forces.shear_force(k, 2) + normal_share * n(k, 2);
  }
  step.direction_weight.head(lanes) = direction_weight.head(lanes);
  step.ratio_weight.head(lanes) = ratio_weight.head(lanes);
  step.flow_start.topRows(lanes) = flow_start.topRows(lanes);
  step.sliding_start.head(lanes).setZero();  // the padding plane stays zero
  for (int k = 0; k < n_planes(); ++k)
    step.sliding_start[k] = start.sliding[k];
}

bool ChangHicherIntegrator::evaluate(const Vector6 &stress, const StepContext &step, bool first_iteration,
                              bool want_jacobian, Evaluation &out, double residual_bound) const
{
  const double l = parameters_.branch_length;
  const double c = step.scale;
  double a, da_dp, da_de;
  interlocking(step.void_ratio, mean_stress(stress), step.tan_phi_mu, a, da_dp, da_de);
  out.interlocking = a;
  const PlaneVectors &n = columns_.normal, &m = columns_.dual;

  // All planes in one loop over plane-wise columns, which the compiler turns into packets of
  // planes: a chain of whole-array expressions stored every intermediate to memory and spent
  // most of an update in loads and stores. The branches of the per-plane law (unsheared,
  // elastic, loading) are selects, and a masked-out plane gets finite stand-ins so that no NaN
  // reaches a sum.
  LocalForces forces;
  PlaneArray inverse_normal, inverse_shear, inverse_gap, required, increment, d_sliding, checked_ratio;
  PlaneVectors flow;
  Eigen::Array<double, padded_planes, 6> spread_flow;
  PlaneArray sliding_weights;
  // The evaluation's own results go to locals first: stores through `out` might alias the
  // law's and the step's arrays, and the compiler would not vectorise the loop.
  PlaneArray sliding, ratio;
  PlaneVectors direction, plastic_increment;
  const double friction_over_stiffness = a * inverse_plastic_stiffness_;
  const Vector6 scaled_stress = c * stress;
  const int lanes = lane_count_;
  for (int k = 0; k < lanes; ++k)
  {
    const double m0 = m(k, 0), m1 = m(k, 1), m2 = m(k, 2), n0 = n(k, 0), n1 = n(k, 1), n2 = n(k, 2);
    const PlaneForce f = plane_force(scaled_stress, m0, m1, m2, n0, n1, n2);
    const double fn = f.normal, tx = f.x, ty = f.y, tz = f.z, shear = f.shear;
    forces.normal[k] = fn;
    forces.shear[k] = shear;
    forces.shear_force(k, 0) = tx, forces.shear_force(k, 1) = ty, forces.shear_force(k, 2) = tz;
    // r = 0 on an unsheared plane: the hyperbola asks for no sliding. Reciprocals once (unsheared
    // planes divide by 1): divisions are costly in the per-plane loop.
    const bool sheared = shear > 0;
    const double inverse_fn = 1.0 / (sheared ? fn : 1.0), inverse_t = 1.0 / (sheared ? shear : 1.0);
    const double r = shear * inverse_fn;
    // No tension, and a plane can carry shear only while it is pressed: a plane with f_n ≤ 0 and
    // any shear, or f_n < 0, is outside the admissible set (its neighbours must carry its share).
    const bool inadmissible = (fn < 0) | (sheared & !(fn > 0));
    checked_ratio[k] = inadmissible ? HUGE_VAL : r;
    const double gap_inverse = 1.0 / (a - r);
    const double plane_required = shear * friction_over_stiffness * gap_inverse;  // inverse of Eq. 10
    const double plane_increment = plane_required - step.sliding_start[k];
    const double plane_d_sliding = plane_increment > 0 ? plane_increment : 0.0;  // > 0 on the loading planes
    sliding[k] = plane_increment > 0 ? plane_required : step.sliding_start[k];  // slides on only while loading
    ratio[k] = r;
    inverse_normal[k] = inverse_fn, inverse_shear[k] = inverse_t, inverse_gap[k] = gap_inverse;
    required[k] = plane_required, increment[k] = plane_increment, d_sliding[k] = plane_d_sliding;

    // Eq. 11 integrated by the trapezoidal rule over the step: the mean of the start and end
    // flow directions (second order; the hyperbola itself is exact, so only this has an error).
    const double dx = tx * inverse_t, dy = ty * inverse_t, dz = tz * inverse_t;
    direction(k, 0) = dx, direction(k, 1) = dy, direction(k, 2) = dz;
    const double rn = step.ratio_weight[k] * r, dw = step.direction_weight[k];
    const double gx = dw * dx - rn * n0 + step.flow_start(k, 0);
    const double gy = dw * dy - rn * n1 + step.flow_start(k, 1);
    const double gz = dw * dz - rn * n2 + step.flow_start(k, 2);
    flow(k, 0) = gx, flow(k, 1) = gy, flow(k, 2) = gz;
    plastic_increment(k, 0) = plane_d_sliding * gx;
    plastic_increment(k, 1) = plane_d_sliding * gy;
    plastic_increment(k, 2) = plane_d_sliding * gz;
    spread_flow(k, 0) = m0 * gx, spread_flow(k, 1) = m1 * gy, spread_flow(k, 2) = m2 * gz;
    spread_flow(k, 3) = m0 * gy + m1 * gx, spread_flow(k, 4) = m0 * gz + m2 * gx, spread_flow(k, 5) = m1 * gz + m2 * gy;
    sliding_weights[k] = columns_.weight[k] / l * plane_d_sliding;
  }
  if (!(checked_ratio.head(lanes).maxCoeff() < a))
    return false;  // a plane in tension or beyond its asymptote: it slides freely, no equilibrium
  out.sliding.head(lanes) = sliding.head(lanes);
  out.ratio.head(lanes) = ratio.head(lanes);
  out.direction.topRows(lanes) = direction.topRows(lanes);
  out.plastic_increment.topRows(lanes) = plastic_increment.topRows(lanes);
  const PlaneArray &fn = forces.normal, &shear = forces.shear, &r = ratio;

  // Elastic part: the strain (linear contacts: one precomputed matrix for all planes) or, with
  // Hertz–Mindlin contacts, its increment Σ (w/l) sym(m ⊗ u), u = s̄ Δf_t + Δ(∫ df_n/k_n) n, where
  // s̄ is the mean of the start and end shear compliances (trapezoidal, like the flow).
  Vector6 elastic_strain;
  NormalCompliance normal_compliance;
  PlaneArray shear_compliance;
  if (hertz_mindlin_)
  {
    hertz_mindlin_normal(fn, lanes, normal_compliance);
    PlaneVectors weighted_increment;  // (w/l) u
    for (int k = 0; k < lanes; ++k)
    {
      shear_compliance[k] =
        0.5 * (step.shear_compliance_start[k] + normal_compliance.compliance[k] / parameters_.kt_over_kn);
      const double normal_change = normal_compliance.displacement[k] - step.normal_displacement_start[k];
      const double weight_over_length = columns_.weight[k] / l;
      for (int i = 0; i < 3; ++i)
        weighted_increment(k, i) =
          weight_over_length *
          (shear_compliance[k] * (forces.shear_force(k, i) - step.shear_force_start(k, i)) + normal_change * n(k, i));
    }
    elastic_strain = spread_sum(m, weighted_increment, lanes);
  }
  else
    elastic_strain = (c / l) * (elastic_compliance_unit_ * stress);
  // The plastic strain Σ (w/l) dΔ sym(m ⊗ g).
  out.residual = elastic_strain + plane_sums(spread_flow, sliding_weights, lanes) - step.target;
  // A line-search trial whose residual does not decrease is rejected by the caller: its
  // Jacobian, the costly part, is never used.
  if (!want_jacobian || !(out.residual.norm() < residual_bound))
    return true;

  // dδ/df = g ⊗ ∂Δ/∂f + dΔ ∂g/∂f, with ∂g/∂f = α_t (I − n⊗n − t⊗t)/T − α_r n ⊗ ∂r/∂f; per plane
  // the 3×3 matrix M = (w c/l) dδ/df = (w c/l) g ⊗ ∂Δ/∂f − β t ⊗ t − n ⊗ (β n + γ ∂r/∂f) + β I,
  // which maps to Pᵀ M P in Voigt space. Again one loop over the planes.
  Eigen::Array<double, padded_planes, 9> local_compliance;  // M_ij in column 3i + j
  // Σ (w/l) x_k sym(m ⊗ g) for two more plane weights x: ∂Δ/∂a (how tan Φ_p(p') couples in)
  // and ∂Δ/∂e (for the tangent).
  Eigen::Array<double, padded_planes, 2> flow_weights;
  const double log_derivative = force_scale_log_derivative(step.void_ratio);
  for (int k = 0; k < lanes; ++k)
  {
    // On the first iteration a plane that sits on its hardening curve is taken as loading, so
    // that the first Newton step is a tangent predictor instead of an elastic overshoot.
    const bool on_curve = (shear[k] > 0) & (step.sliding_start[k] > 0) & (increment[k] > -1e-10 * step.sliding_start[k]);
    const double active = (increment[k] > 0) | (first_iteration & on_curve) ? 1.0 : 0.0;
    const double hyperbola_slope = inverse_plastic_stiffness_ * inverse_gap[k];  // 1/(k_p (a − r))
    const double slope_ratio = a * a * fn[k] * hyperbola_slope * inverse_gap[k];
    const double slope_normal = r[k] * a * hyperbola_slope;
    const double d_sliding_d_friction = -shear[k] * r[k] * hyperbola_slope * inverse_gap[k];
    const double n_k[3] = {n(k, 0), n(k, 1), n(k, 2)};
    const double t_k[3] = {direction(k, 0), direction(k, 1), direction(k, 2)};
    double ratio_gradient[3], d_sliding_d_force[3];  // ∂r/∂f and ∂Δ/∂f
    for (int j = 0; j < 3; ++j)
    {
      ratio_gradient[j] = (t_k[j] - r[k] * n_k[j]) * inverse_normal[k];
      d_sliding_d_force[j] = slope_ratio * ratio_gradient[j] + slope_normal * n_k[j];
    }
    const double scale = columns_.weight[k] * (c / l);
    const double beta = scale * d_sliding[k] * step.direction_weight[k] * inverse_shear[k];
    const double gamma = scale * d_sliding[k] * step.ratio_weight[k];
    for (int i = 0; i < 3; ++i)
    {
      const double scaled_flow = active * scale * flow(k, i), scaled_direction = beta * t_k[i];
      for (int j = 0; j < 3; ++j)
        local_compliance(k, 3 * i + j) = scaled_flow * d_sliding_d_force[j] - scaled_direction * t_k[j] -
                                         n_k[i] * (beta * n_k[j] + gamma * ratio_gradient[j]) + (i == j ? beta : 0.0);
    }
    const double weight_over_length = columns_.weight[k] / l;
    flow_weights(k, 0) = active * weight_over_length * d_sliding_d_friction;
    flow_weights(k, 1) = active * weight_over_length * (log_derivative * required[k] + d_sliding_d_friction * da_de);
  }
  Vector6 elastic_void_ratio_derivative;  // ∂(elastic part)/∂e at fixed σ, over d ln c/de
  if (hertz_mindlin_)
  {
    // (w c/l) ∂u/∂f = (w c/l)[s̄ I + (1/k_n − s̄) n ⊗ n + ½ d(1/k_t)/df_n Δf_t ⊗ n].
    PlaneVectors force_response;  // (w/l)(∂u/∂f) f
    for (int k = 0; k < lanes; ++k)
    {
      const double scale = columns_.weight[k] * (c / l);
      const double half_shear_slope = 0.5 * normal_compliance.slope[k] / parameters_.kt_over_kn;
      const double weight_over_length = columns_.weight[k] / l;
      for (int i = 0; i < 3; ++i)
      {
        const double shear_change = forces.shear_force(k, i) - step.shear_force_start(k, i);
        // Row i of the n-column term.
        const double elastic_partner =
          scale * ((normal_compliance.compliance[k] - shear_compliance[k]) * n(k, i) + half_shear_slope * shear_change);
        force_response(k, i) =
          weight_over_length * (shear_compliance[k] * forces.shear_force(k, i) +
                                (normal_compliance.compliance[k] * n(k, i) + half_shear_slope * shear_change) * fn[k]);
        for (int j = 0; j < 3; ++j)
          local_compliance(k, 3 * i + j) += elastic_partner * n(k, j);
        local_compliance(k, 4 * i) += scale * shear_compliance[k];
      }
    }
    out.jacobian.setZero();
    elastic_void_ratio_derivative = spread_sum(m, force_response, lanes);
  }
  else
  {
    out.jacobian = (c / l) * elastic_compliance_unit_;
    elastic_void_ratio_derivative = elastic_strain;  // linear in c
  }
  add_spread_moments(out.jacobian, plane_sums(columns_.dual_products, local_compliance, lanes));

  const Eigen::Matrix<double, 6, 2> flow_sums = plane_sums(spread_flow, flow_weights, lanes);
  out.residual_void_ratio = log_derivative * elastic_void_ratio_derivative + flow_sums.col(1);
  out.jacobian += flow_sums.col(0) * ((da_dp / 3.0) * voigt_identity).transpose();
  return true;
}

Vector6 ChangHicherIntegrator::flow_integration_error(const Vector6 &stress, const StepContext &step,
                                               const Evaluation &evaluation) const
{
  // The one-interval trapezoid A1 against the two-interval one A2 along the straight stress path
  // from σ_n to σ_{n+1}: the sliding at its middle is exact (closed form), the direction is
  // evaluated there, and (4/3)(A1 − A2) estimates A1's error (Richardson, second order).
  const ChangHicherPointState &start = *step.start;
  const double l = parameters_.branch_length;
  const Vector6 middle = 0.5 * (start.stress + stress);
  const double c_middle = 0.5 * (step.scale_start + step.scale);
  const double a_middle =
    interlocking_friction(0.5 * (start.void_ratio + step.void_ratio), mean_stress(middle), step.tan_phi_mu);
  const PlaneVectors &n = columns_.normal, &m = columns_.dual;
  PlaneVectors weighted_error;  // (4/3)(w/l)(A1 − A2) per plane, zero where the plane did not slide
  const Vector6 scaled_middle = c_middle * middle;
  const int lanes = lane_count_;
  for (int k = 0; k < lanes; ++k)
  {
    // The flow direction g = t + (tanΦ_0 − r) n at the end (from the evaluation) and the middle.
    const double n_k[3] = {n(k, 0), n(k, 1), n(k, 2)};
    const PlaneForce f = plane_force(scaled_middle, m(k, 0), m(k, 1), m(k, 2), n_k[0], n_k[1], n_k[2]);
    const bool pressed = f.normal > 0, sheared = f.shear > 0;
    const double ratio_middle = (pressed ? f.shear : 0.0) / (pressed ? f.normal : 1.0);
    const double inverse_shear_middle = (sheared ? 1.0 : 0.0) / (sheared ? f.shear : 1.0);
    const double tangential_middle[3] = {f.x, f.y, f.z};
    // Only the planes that slid in the step have a flow error. The sliding at the middle is held
    // within the step's; a middle beyond the asymptote takes the end's.
    const double sliding_start = step.sliding_start[k], sliding_end = evaluation.sliding[k];
    const double d_sliding = sliding_end - sliding_start;
    const bool slid = d_sliding > 0, below_asymptote = ratio_middle < a_middle;
    const double hyperbola = f.shear * a_middle / (plastic_stiffness_ * (below_asymptote ? a_middle - ratio_middle : 1.0));
    const double held = hyperbola > sliding_start ? hyperbola : sliding_start;
    const double sliding_middle = below_asymptote & (held < sliding_end) ? held : sliding_end;
    const double first = sliding_middle - sliding_start, second = sliding_end - sliding_middle;
    const double inverse_d_sliding = 1.0 / (slid ? d_sliding : 1.0);
    const double weight = (slid ? (4.0 / 3.0) / l : 0.0) * columns_.weight[k];
    for (int i = 0; i < 3; ++i)
    {
      const double flow_end = evaluation.direction(k, i) + (step.tan_phi_0 - evaluation.ratio[k]) * n_k[i];
      const double flow_middle = tangential_middle[i] * inverse_shear_middle + (step.tan_phi_0 - ratio_middle) * n_k[i];
      // The start direction as the step's rule sees it (see StepContext).
      const double increment = evaluation.plastic_increment(k, i);
      const double flow_start = 2 * increment * inverse_d_sliding - flow_end;
      weighted_error(k, i) =
        weight * (increment - (0.5 * (flow_start + flow_middle) * first + 0.5 * (flow_middle + flow_end) * second));
    }
  }
  return spread_sum(m, weighted_error, lanes);
}

bool ChangHicherIntegrator::continuum_tangent(const ChangHicherPointState &state, Matrix6 &tangent) const
{
  StepContext context;
  Evaluation evaluation;
  prepare_step(state, Vector6::Zero(), state.void_ratio, own_frictions(), context);
  if (!evaluate(state.stress, context, true, true, evaluation))
    return false;
  Eigen::PartialPivLU<Matrix6> lu;
  lu.compute(evaluation.jacobian);
  // D = J⁻¹ (I + (1+e) ∂R/∂e ⊗ 1): the compliance's inverse and the coupling through e.
  tangent = lu.solve(Matrix6::Identity() +
                     (1 + state.void_ratio) * evaluation.residual_void_ratio * voigt_identity.transpose());
  return true;
}

bool ChangHicherIntegrator::state_at_stress(const ChangHicherPointState &start, const Vector6 &strain_increment,
                                            double eroded_fraction_end, const Vector6 &stress,
                                            ChangHicherPointState &end) const
{
  const double specific_volume = start.specific_volume * std::exp(-volumetric_strain(strain_increment));
  const double e = specific_volume / (1 - eroded_fraction_end) - 1;
  StepContext context;
  Evaluation evaluation;
  prepare_step(start, strain_increment, e, own_frictions(), context);
  if (!evaluate(stress, context, false, false, evaluation))
    return false;
  if (&end != &start)
    end = start;
  end.stress = stress;
  end.void_ratio = e;
  end.eroded_fraction = eroded_fraction_end;
  end.specific_volume = specific_volume;
  for (int p = 0; p < n_planes(); ++p)
  {
    end.sliding[p] = evaluation.sliding[p];
    end.plastic_displacement[p] += evaluation.plastic_increment.row(p).transpose().matrix();
  }
  return true;
}
}  // namespace suffusion::material
