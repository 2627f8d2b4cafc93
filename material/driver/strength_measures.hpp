#pragma once
// The scalar figures the seed quotes for its analytical model, computed from the point driver's
// runs exactly as material/scripts/showcase.py computes them from suffusion-point's output: the
// Mohr–Coulomb envelope of the drained triaxials' peaks, the peak of a degraded sample, the
// largest contraction and the stress ratio at the end of a drained triaxial to 25 %.
// suffusion-calibrate --targets fits cards to these figures.

#include "load_tests.hpp"

#include <optional>
#include <vector>

namespace suffusion::material
{
/// The record of the largest stress ratio (the first of equal ones).
const LoadRecord &peak_record(const LoadTestResult &result);

/// Least-squares Mohr–Coulomb envelope t = s sin φ + c cos φ through the points
/// s = (σ1 + σ3)/2, t = (σ1 − σ3)/2 of the given records (at least two at different s) [deg].
double envelope_friction_deg(const std::vector<LoadRecord> &peaks);

/// Runs with the driver's default steps (those of `suffusion-point`); `limits` gives only the
/// tolerance and the budgets (max_substeps, max_updates), the rest is set here. Each figure is
/// empty where the law finds no equilibrium before the run's end: it does not exist then.
/// The envelope of the peaks of drained triaxials to 25 % at the given confining stresses.
std::optional<double> intact_envelope_friction_deg(const ChangHicherIntegrator &law, const std::vector<double> &pressures,
                                                   const LoadTestOptions &limits = {});
/// Samples eroded to `fe_max` at p0 from each stress ratio, then sheared drained to 25 %: the
/// friction angle of the largest peak q/p of those triaxials after erosion (showcase.py's
/// "degraded" angle over the seed's seven ratios; every stable η gives the same to three digits
/// on the seed card, but one of them can find no equilibrium in its first triaxial step: on the
/// seed card with k_p/k_n = 0.999 the one from η = 0 does). Empty when no sample reaches it.
std::optional<double> degraded_friction_deg(const ChangHicherIntegrator &law, double p0, double fe_max,
                                            const std::vector<double> &stress_ratios,
                                            const LoadTestOptions &limits = {});
/// The largest volumetric strain (compression positive) of a drained triaxial to 25 % at p0.
std::optional<double> peak_contraction(const ChangHicherIntegrator &law, double p0, const LoadTestOptions &limits = {});
/// q/p at the end of a drained triaxial to 25 % at p0 (the law's critical state, reached or not).
std::optional<double> final_stress_ratio(const ChangHicherIntegrator &law, double p0, const LoadTestOptions &limits = {});
}  // namespace suffusion::material
