#include "strength_measures.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace suffusion::material
{
namespace
{
/// The caller's tolerance and budgets with the driver's defaults for everything else.
LoadTestOptions default_test(const LoadTestOptions &limits)
{
  LoadTestOptions options;
  options.tolerance = limits.tolerance;
  options.max_substeps = limits.max_substeps;
  options.max_updates = limits.max_updates;
  return options;
}

std::optional<LoadTestResult> drained_triaxial_to_the_end(const ChangHicherIntegrator &law, double p0,
                                                          const LoadTestOptions &limits)
{
  LoadTestOptions options = default_test(limits);
  options.p0 = p0;
  LoadTestResult run = run_load_test(law, "drained-triaxial", options);
  if (run.failed)
    return std::nullopt;
  return run;
}
}  // namespace

const LoadRecord &peak_record(const LoadTestResult &result)
{
  return *std::max_element(result.records.begin(), result.records.end(),
                           [](const LoadRecord &a, const LoadRecord &b) {
                             return stress_ratio(a.stress) < stress_ratio(b.stress);
                           });
}

double envelope_friction_deg(const std::vector<LoadRecord> &peaks)
{
  double mean_s = 0, mean_t = 0;
  for (const LoadRecord &r : peaks)
  {
    mean_s += 0.5 * (r.stress[0] + r.stress[2]) / peaks.size();
    mean_t += 0.5 * (r.stress[0] - r.stress[2]) / peaks.size();
  }
  double covariance = 0, variance = 0;
  for (const LoadRecord &r : peaks)
  {
    const double s = 0.5 * (r.stress[0] + r.stress[2]) - mean_s;
    covariance += s * (0.5 * (r.stress[0] - r.stress[2]) - mean_t);
    variance += s * s;
  }
  if (!(variance > 0))
    throw std::invalid_argument("envelope_friction_deg: the peaks need at least two different mean stresses");
  return std::asin(std::clamp(covariance / variance, -1.0, 1.0)) * 180.0 / M_PI;
}

std::optional<double> intact_envelope_friction_deg(const ChangHicherIntegrator &law, const std::vector<double> &pressures,
                                                   const LoadTestOptions &limits)
{
  std::vector<LoadRecord> peaks;
  for (const double p0 : pressures)
  {
    const std::optional<LoadTestResult> run = drained_triaxial_to_the_end(law, p0, limits);
    if (!run)
      return std::nullopt;
    peaks.push_back(peak_record(*run));
  }
  return envelope_friction_deg(peaks);
}

std::optional<double> degraded_friction_deg(const ChangHicherIntegrator &law, double p0, double fe_max,
                                            const std::vector<double> &stress_ratios,
                                            const LoadTestOptions &limits)
{
  double peak_eta = -1;
  for (const double eta : stress_ratios)
  {
    LoadTestOptions options = default_test(limits);
    options.p0 = p0;
    options.eta = eta;
    options.fe_max = fe_max;
    options.continue_axial_strain = 0.25;
    // As showcase.py: every record of the triaxial after erosion counts, also of one that later
    // finds no equilibrium.
    for (const LoadRecord &r : run_load_test(law, "erosion", options).records)
      if (r.stage == "triaxial-after-erosion")
        peak_eta = std::max(peak_eta, stress_ratio(r.stress));
  }
  if (peak_eta < 0)
    return std::nullopt;
  return friction_angle_deg(peak_eta);
}

std::optional<double> peak_contraction(const ChangHicherIntegrator &law, double p0, const LoadTestOptions &limits)
{
  const std::optional<LoadTestResult> run = drained_triaxial_to_the_end(law, p0, limits);
  if (!run)
    return std::nullopt;
  double most = 0;
  for (const LoadRecord &r : run->records)
    most = std::max(most, volumetric_strain(r.strain));
  return most;
}

std::optional<double> final_stress_ratio(const ChangHicherIntegrator &law, double p0, const LoadTestOptions &limits)
{
  const std::optional<LoadTestResult> run = drained_triaxial_to_the_end(law, p0, limits);
  if (!run)
    return std::nullopt;
  return stress_ratio(run->records.back().stress);
}
}  // namespace suffusion::material
