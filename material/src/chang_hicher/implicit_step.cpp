// One implicit step: the local Newton on the stress with its line search and its starts
// (the last tangent's prediction, the start stress, an isotropic compression, a relaxed start).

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

bool ChangHicherIntegrator::relaxed_start(const ChangHicherPointState &start, const StepContext &step,
                                          Vector6 &stress) const
{
  const double p = mean_stress(start.stress);
  const double ratio = largest_plane_ratio(start.stress);
  const double a_end = interlocking_friction(step.void_ratio, p, step.tan_phi_mu);
  if (!(p > 0) || !(ratio >= a_end) || !std::isfinite(ratio))
    return false;
  // The start's own mobilisation, under the friction that reached it, kept below the asymptote.
  const double a_start = interlocking_friction(start.void_ratio, p, frictions_of(start).interparticle);
  const double mobilisation = std::min(ratio / a_start, 0.99);
  const double target = mobilisation * a_end;
  const Vector6 isotropic = p * voigt_identity, deviator = start.stress - isotropic;
  if (!(largest_plane_ratio(isotropic) < target))
    return false;
  // The largest ratio grows with the deviator's scale: bisection for the scale that meets the
  // target (relative width 1e-6; the Newton that follows does the rest).
  double inside = 0, outside = 1;
  while (outside - inside > 1e-6)
  {
    const double middle = 0.5 * (inside + outside);
    (largest_plane_ratio(isotropic + middle * deviator) < target ? inside : outside) = middle;
  }
  stress = isotropic + inside * deviator;
  return true;
}

bool ChangHicherIntegrator::solve_stress(const StepContext &context, const NewtonTolerances &tolerance, bool want_tangent,
                                  bool from_start, Vector6 &stress, Evaluation &evaluation,
                                  Eigen::PartialPivLU<Matrix6> &lu, int &iterations) const
{
  if (!evaluate(stress, context, from_start, true, evaluation))
    return false;
  // The iterate and the trial alternate between two buffers (an Evaluation is a few kB); the
  // caller's gets the converged one.
  Evaluation other;
  Evaluation *current = &evaluation, *trial = &other;
  const auto converged = [&] {
    if (current != &evaluation)
      evaluation = *current;
    return true;
  };
  constexpr int max_iterations = 30;
  const double final_correction = std::sqrt(tolerance.converged);  // its square is the tolerance
  bool chord = false;  // the current iterate has no Jacobian: its correction uses the last factors
  // Where planes sit at neutral loading the iterates can alternate between two sets of loading
  // planes with a residual that no longer falls; such a step needs sub-steps, and the iterations
  // left to the cap would be wasted. Give up after `stall_limit` iterations without a residual
  // below `stall_fraction` of the smallest so far.
  constexpr int stall_limit = 5;
  constexpr double stall_fraction = 0.9;
  double smallest_residual = current->residual.norm();
  int stalled = 0;
  for (iterations = 1; iterations <= max_iterations; ++iterations)
  {
    if (!chord)
      lu.compute(current->jacobian);
    const Vector6 correction = -lu.solve(current->residual);
    if (!correction.allFinite())
      return false;
    const double size = correction.cwiseAbs().maxCoeff() / std::max(stress.cwiseAbs().maxCoeff(), parameters_.p_floor);
    // A chord correction converges linearly and its iterate has no Jacobian for the tangent:
    // it never ends the iteration.
    if (size <= tolerance.converged && !chord)
      return converged();
    if (size <= final_correction && !chord)
    {
      // Newton converges quadratically: after a correction this small the error is of its
      // square, far below the tolerance. Apply it and refresh the state, unless the correction
      // is below `keep_iterate`: then the iterate's per-plane history and Jacobian are kept,
      // since they differ from those at the corrected stress by far less than the tangent's
      // accuracy (material/docs/design.md). Above it, near an asymptote
      // (compliance ∝ 1/(a − r)²), the tangent needs the Jacobian at the corrected stress.
      if (size <= tolerance.keep_iterate)
      {
        stress += correction;
        return converged();
      }
      if (evaluate(stress + correction, context, false, want_tangent, *trial))
      {
        stress += correction;
        if (want_tangent)
          lu.compute(trial->jacobian);
        else  // the previous iterate's factors and e-coupling serve the error estimate
          trial->residual_void_ratio = current->residual_void_ratio;
        current = trial;
        return converged();
      }
    }
    // Backtrack to stay inside the admissible set (every plane below its asymptote) and to make
    // the residual decrease. When the full step is admissible but overshoots (the compliance
    // grows towards the asymptotes, so a tangent step from the start goes too far), the step
    // that minimises the residual interpolated linearly along the correction is tried next.
    //
    // The next correction will be about 4 size² (quadratic convergence). Where that is above
    // `keep_iterate` the iterate after it needs a Jacobian of its own for the tangent anyway, so
    // a chord correction with the current factors serves (it contracts by ~size × the
    // compliance's sensitivity) and the trial skips its Jacobian; above 2e-4 it would contract
    // too little to finish in the same number of evaluations.
    const bool chord_next = !chord && 4 * size * size > tolerance.keep_iterate && size <= 2e-4;
    chord = false;
    const double residual_norm = current->residual.norm();
    double step = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 30; ++halving)
    {
      const double bound = halving >= 6 ? HUGE_VAL : (1 - 1e-4 * step) * residual_norm;
      const bool full_step = halving == 0;
      const bool admissible =
        evaluate(stress + step * correction, context, false, !(chord_next && full_step), *trial, bound);
      if (admissible && trial->residual.norm() < bound)
      {
        accepted = true;
        chord = chord_next && full_step;
        break;
      }
      const Vector6 change = admissible ? Vector6(trial->residual - current->residual) : Vector6::Zero();
      if (halving == 0 && change.squaredNorm() > 0)
        step = std::clamp(-current->residual.dot(change) / change.squaredNorm(), 0.1, 0.9);
      else
        step *= 0.5;
    }
    if (!accepted)
      return false;
    stress += step * correction;
    std::swap(current, trial);
    const double residual_now = current->residual.norm();
    if (residual_now < stall_fraction * smallest_residual)
      smallest_residual = residual_now, stalled = 0;
    else if (++stalled >= stall_limit)
      return false;
  }
  return false;
}

IntegrationReport ChangHicherIntegrator::integrate(const ChangHicherPointState &start,
                                            const Vector6 &strain_increment,
                                            double eroded_fraction_end, ChangHicherPointState &end,
                                            Matrix6 *tangent,
                                            const IntegrationOptions &options) const
{
  return integrate_step(start, strain_increment, eroded_fraction_end, own_frictions(), end, tangent, options, nullptr);
}

IntegrationReport ChangHicherIntegrator::integrate_step(const ChangHicherPointState &start, const Vector6 &strain_increment,
                                                 double eroded_fraction_end, const Frictions &frictions_end,
                                                 ChangHicherPointState &end, Matrix6 *tangent,
                                                 const IntegrationOptions &options, const SubstepChain *chain) const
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
  StepContext context;
  prepare_step(start, strain_increment, e, frictions_end, context);
  // Newton solves the stress far below the step's tolerance (the tangent is that of the
  // solved equations); the iterate's history is kept after a last correction below a
  // hundredth of the tolerance (at most 1e-8), so that it adds ~1 % to the step's error.
  const NewtonTolerances newton_tolerance{std::min(1e-10, 1e-3 * tolerance), std::min(1e-8, 1e-2 * tolerance)};

  Evaluation evaluation;
  Vector6 stress;
  Eigen::PartialPivLU<Matrix6> lu;
  bool converged = false;
  if (!start.tangent.isZero(0))
  {
    // The last step's tangent predicts this one; where its prediction is inadmissible or Newton
    // does not converge from it (a reversal towards a plane's asymptote), the start stress is
    // the safer guess.
    stress = start.stress + start.tangent * strain_increment;
    converged = solve_stress(context, newton_tolerance, tangent != nullptr, false, stress, evaluation, lu,
                             report.newton_iterations);
  }
  if (!converged)
  {
    stress = start.stress;
    int more = 0;
    converged = solve_stress(context, newton_tolerance, tangent != nullptr, true, stress, evaluation, lu, more);
    report.newton_iterations += more;
  }
  const double volume_strain = volumetric_strain(strain_increment);
  const double start_mean = mean_stress(start.stress);
  // The end mean stress of an isotropic elastic response to the step's volume strain.
  const double isotropic_end =
    converged ? 0.0 : isotropic_mean_stress(start_mean, context.scale_start, volume_strain, context.scale);
  if (!converged && volume_strain > 0)
  {
    // From (near) zero stress every point of the ray towards an inadmissible elastic trial is
    // inadmissible too (the law is homogeneous in σ), so the line search cannot help. An
    // isotropic compression of the start is admissible and a better start for Newton.
    stress = start.stress + (isotropic_end - start_mean) * voigt_identity;
    int more = 0;
    converged = solve_stress(context, newton_tolerance, tangent != nullptr, true, stress, evaluation, lu, more);
    report.newton_iterations += more;
  }

  if (!converged && isotropic_end > parameters_.p_floor && relaxed_start(start, context, stress))
  {
    int more = 0;
    converged = solve_stress(context, newton_tolerance, tangent != nullptr, true, stress, evaluation, lu, more);
    report.newton_iterations += more;
  }

  if (!converged)
  {
    // An increment that pulls the grains apart, or shears them without the confinement to carry
    // it: the elastic estimate of the end mean stress (the isotropic response of the contacts)
    // falls to the floor p_floor or below. This is the surface of a slope or a crest, where a
    // cohesionless soil opens instead of carrying tension or shear at zero confinement.
    if (isotropic_end <= parameters_.p_floor)
    {
      end = start;
      end.stress.setZero();
      end.tangent.setZero();
      end.error_coefficient = 0;
      end.void_ratio = e;
      end.eroded_fraction = eroded_fraction_end;
      end.specific_volume = specific_volume;
      end.tan_phi_mu = context.tan_phi_mu;
      end.tan_phi_0 = context.tan_phi_0;
      if (tangent)
        *tangent = 1e-3 * elastic_tangent(Vector6::Zero(), e);
      if (chain)
      {
        // The opened point's stress no longer depends on the strain; its history is kept.
        chain->end->stress.setZero();
        chain->end->sliding = chain->start->sliding;
        chain->end->void_ratio = void_ratio_sensitivity(chain->start->void_ratio, start.void_ratio, e, chain->fraction);
      }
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
  end.tan_phi_mu = context.tan_phi_mu;
  end.tan_phi_0 = context.tan_phi_0;
  const double strain_size = strain_increment.norm();
  end.error_coefficient = strain_size > 0 ? report.error_estimate / (strain_size * strain_size * strain_size) : 0.0;
  const int n = n_planes();
  for (int k = 0; k < n; ++k)
  {
    end.sliding[k] = evaluation.sliding[k];
    end.plastic_displacement[k] = start.plastic_displacement[k] + evaluation.plastic_increment.row(k).transpose().matrix();
  }
  // dσ/dε = J⁻¹ (I + (1+e) ∂R/∂e ⊗ 1): the strain moves e as well as the residual. Solved by
  // columns: Eigen's solve with a matrix right-hand side takes a generic blocked path that costs
  // five times as much for a 6×6.
  for (int column = 0; column < 6; ++column)
  {
    Vector6 right_hand_side = (1 + e) * (column < 3 ? 1.0 : 0.0) * evaluation.residual_void_ratio;
    right_hand_side[column] += 1;
    end.tangent.col(column) = lu.solve(right_hand_side);
  }
  if (tangent)
    *tangent = end.tangent;
  if (chain && tangent)
    propagate_sensitivity(context, evaluation, lu, stress, *chain);
  return report;
}
}  // namespace suffusion::material
