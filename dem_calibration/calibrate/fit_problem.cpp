#include "fit_problem.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "input_error.hpp"
#include "law_run_budget.hpp"
#include "load_tests.hpp"
#include "suffusion/material/chang_hicher_integrator.hpp"
#include "suffusion/material/voigt.hpp"

namespace suffusion::calibration {
namespace {

using material::ChangHicherParameters;

/// (1 + e) e: N/V ∝ 1 / ((1 + e) e) at a given number of grains (MODEL.md, Eq. 14).
double packing_factor(double e) { return (1 + e) * e; }

double root_mean_square(const double* values, std::size_t n) {
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += values[i] * values[i];
  return std::sqrt(sum / n);
}

}  // namespace

FitProblem::FitProblem(std::vector<CalibrationTest> tests, std::vector<FittedKey> keys, std::vector<TiedKey> tied,
                       const ChangHicherParameters& start, FitSettings settings)
    : tests_(std::move(tests)), keys_(std::move(keys)), tied_(std::move(tied)), card_(start), settings_(settings) {
  for (const FittedKey& key : keys_) contact_density_fitted_ |= key.name == "contact_density";
  const CalibrationTest& reference = tests_.front();
  card_.contact_density *= packing_factor(card_.e0) / packing_factor(reference.void_ratio);
  card_.e0 = reference.void_ratio;
  if (reference.contact_density) card_.contact_density = *reference.contact_density;
  if (settings_.tolerance > 0) card_.tolerance = settings_.tolerance;
  double eta_max = 0, eps_vol_max = 0;
  for (const CalibrationTest& test : tests_)
    for (std::size_t i = 0; i < test.eta.size(); ++i) {
      eta_max = std::max(eta_max, std::abs(test.eta[i]));
      eps_vol_max = std::max(eps_vol_max, std::abs(test.eps_vol[i]));
    }
  if (eta_max > 0) eta_scale_ = eta_max;
  if (eps_vol_max > 0) eps_vol_scale_ = eps_vol_max;
}

ChangHicherParameters FitProblem::card_parameters(const double* x) const {
  return with_fitted_values(card_, keys_, tied_, x);
}

ChangHicherParameters FitProblem::test_parameters(const double* x, std::size_t t) const {
  ChangHicherParameters p = card_parameters(x);
  const CalibrationTest& test = tests_[t];
  if (test.contact_density && !contact_density_fitted_)
    p.contact_density = *test.contact_density;
  else
    p.contact_density *= packing_factor(p.e0) / packing_factor(test.void_ratio);
  p.e0 = test.void_ratio;
  return p;
}

ModelCurve FitProblem::simulate(const ChangHicherParameters& parameters, const CalibrationTest& test) const {
  material::LoadTestOptions options;
  options.p0 = test.confining;
  options.axial_strain = test.eps_axial.back();
  options.steps = std::max(2, static_cast<int>(std::ceil(options.axial_strain / settings_.step_strain)));
  options.max_substeps = max_substeps_per_increment;
  options.max_updates = max_updates_per_step * options.steps;
  const material::ChangHicherIntegrator law(parameters);
  const material::LoadTestResult run = material::run_load_test(law, "drained-triaxial", options);
  std::vector<double> strain, eta, eps_vol;
  for (const material::LoadRecord& record : run.records) {
    strain.push_back(record.strain[0]);
    eta.push_back(material::stress_ratio(record.stress));
    eps_vol.push_back(material::volumetric_strain(record.strain));
  }
  ModelCurve curve;
  curve.failed = run.failed;
  curve.failed_at_axial_strain = strain.back();
  for (double at : test.eps_axial) {
    curve.eta.push_back(interpolate(strain, eta, at));
    curve.eps_vol.push_back(interpolate(strain, eps_vol, at));
  }
  return curve;
}

bool FitProblem::residuals(const double* x, std::size_t t, double* out) const {
  const CalibrationTest& test = tests_[t];
  const ModelCurve model = simulate(test_parameters(x, t), test);
  const std::size_t n = test.eps_axial.size();
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = (model.eta[i] - test.eta[i]) / eta_scale_;
    out[n + i] = settings_.volumetric_weight * (model.eps_vol[i] - test.eps_vol[i]) / eps_vol_scale_;
  }
  return !model.failed;
}

FitResult FitProblem::solve() const {
  const auto clock_start = std::chrono::steady_clock::now();
  std::vector<double> start;
  for (const FittedKey& key : keys_) start.push_back(card_.*key.member);
  // A start card whose law fails a test gives the optimizer nothing to start from.
  for (std::size_t t = 0; t < tests_.size(); ++t) {
    const ModelCurve curve = simulate(test_parameters(start.data(), t), tests_[t]);
    if (curve.failed) {
      std::ostringstream message;
      message << tests_[t].curve.source << ": the law with the start card finds no equilibrium beyond axial strain "
              << curve.failed_at_axial_strain << " (choose another --start)";
      throw InputError(message.str());
    }
  }
  std::vector<ResidualBlock> blocks;
  for (std::size_t t = 0; t < tests_.size(); ++t)
    blocks.push_back({residuals_per_test(t), [this, t](const double* x, double* out) { return residuals(x, t, out); }});
  std::vector<std::string> warnings;
  const std::string degenerate = degeneracy_warning(keys_, tied_);
  if (!degenerate.empty()) warnings.push_back(degenerate);
  FitResult result;
  static_cast<LeastSquaresResult&>(result) = solve_least_squares(
      keys_, start, blocks, {settings_.max_iterations, settings_.threads, settings_.progress}, warnings);
  const std::vector<double>& x = result.values;

  result.card = card_parameters(x.data());
  for (std::size_t t = 0; t < tests_.size(); ++t) {
    const CalibrationTest& test = tests_[t];
    ModelCurve curve = simulate(test_parameters(x.data(), t), test);
    std::vector<double> eta_error, eps_vol_error;
    for (std::size_t i = 0; i < test.eps_axial.size(); ++i) {
      eta_error.push_back(curve.eta[i] - test.eta[i]);
      eps_vol_error.push_back(curve.eps_vol[i] - test.eps_vol[i]);
    }
    TestResidual residual;
    residual.rms_eta = root_mean_square(eta_error.data(), eta_error.size());
    residual.rms_eps_vol = root_mean_square(eps_vol_error.data(), eps_vol_error.size());
    residual.model_failed = curve.failed;
    if (curve.failed) {
      std::ostringstream warning;
      warning << test.curve.source << ": the fitted law finds no equilibrium beyond axial strain "
              << curve.failed_at_axial_strain << " (its last values are compared beyond)";
      result.warnings.push_back(warning.str());
    }
    result.tests.push_back(residual);
    result.curves.push_back(std::move(curve));
  }
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return result;
}

}  // namespace suffusion::calibration
