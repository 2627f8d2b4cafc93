#include "fit_problem.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <ceres/ceres.h>

#include "input_error.hpp"
#include "load_tests.hpp"
#include "suffusion/material/chang_hicher.hpp"
#include "suffusion/material/voigt.hpp"

namespace suffusion::calibration {
namespace {

using material::ChangHicherParameters;

/// (1 + e) e: N/V ∝ 1 / ((1 + e) e) at a given number of grains (MODEL.md, Eq. 14).
double packing_factor(double e) { return (1 + e) * e; }

/// The law's η and ε_v are smooth in the parameters only to the integrator's tolerance (its
/// sub-step choice jumps), so the derivative step must be far above that noise: at the default
/// 1e-6 a relative step of 1e-3 keeps the noise in the Jacobian near 1e-3 of its size while the
/// central difference's own error (h²) stays below it.
constexpr double relative_step = 1e-3;

/// A law run near the edge of equilibrium can sub-step and halve its steps almost without end
/// (minutes for one trial card). A sound card needs 2–5 updates per step at the default step
/// strain, a very strong one 60; past these budgets the run counts as failed, which the
/// optimizer treats as infeasible.
constexpr int max_substeps_per_increment = 100;
constexpr long max_updates_per_step = 100;

/// One test's residual block for Ceres.
class TestCost {
 public:
  TestCost(const FitProblem& problem, std::size_t test, std::atomic<long>& evaluations)
      : problem_(problem), test_(test), evaluations_(evaluations) {}
  bool operator()(double const* const* parameters, double* residuals) const {
    ++evaluations_;
    if (!problem_.residuals(parameters[0], test_, residuals)) return false;
    for (std::size_t i = 0; i < problem_.residuals_per_test(test_); ++i)
      if (!std::isfinite(residuals[i])) return false;
    return true;
  }

 private:
  const FitProblem& problem_;
  std::size_t test_;
  std::atomic<long>& evaluations_;
};

class ProgressLine : public ceres::IterationCallback {
 public:
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    std::fprintf(stderr, "iteration %d: cost %.6g, |step| %.3g, %.1f s\n", s.iteration, s.cost, s.step_norm,
                 s.cumulative_time_in_seconds);
    return ceres::SOLVER_CONTINUE;
  }
};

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
  ChangHicherParameters p = card_;
  for (std::size_t k = 0; k < keys_.size(); ++k) p.*keys_[k].member = x[k];
  for (const TiedKey& tie : tied_) p.*tie.member = x[tie.source];
  return p;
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
  const material::ChangHicherLaw law(parameters);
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
  FitResult result;
  std::vector<double> x;
  for (const FittedKey& key : keys_) {
    result.keys.push_back(key.name);
    x.push_back(card_.*key.member);
    result.lower.push_back(key.lower);
    result.upper.push_back(key.upper);
  }
  result.start = x;
  const std::string degenerate = degeneracy_warning(keys_, tied_);
  if (!degenerate.empty()) result.warnings.push_back(degenerate);
  const int n_keys = static_cast<int>(x.size());

  // A start card whose law fails a test gives the optimizer nothing to start from.
  for (std::size_t t = 0; t < tests_.size(); ++t) {
    const ModelCurve curve = simulate(test_parameters(x.data(), t), tests_[t]);
    if (curve.failed) {
      std::ostringstream message;
      message << tests_[t].curve.source << ": the law with the start card finds no equilibrium beyond axial strain "
              << curve.failed_at_axial_strain << " (choose another --start)";
      throw InputError(message.str());
    }
  }

  std::atomic<long> evaluations{0};
  ceres::Problem problem;
  ceres::NumericDiffOptions differences;
  differences.relative_step_size = relative_step;
  for (std::size_t t = 0; t < tests_.size(); ++t) {
    auto* cost = new ceres::DynamicNumericDiffCostFunction<TestCost, ceres::CENTRAL>(
        new TestCost(*this, t, evaluations), ceres::TAKE_OWNERSHIP, differences);
    cost->AddParameterBlock(n_keys);
    cost->SetNumResiduals(static_cast<int>(residuals_per_test(t)));
    problem.AddResidualBlock(cost, nullptr, x.data());
    result.residual_count += residuals_per_test(t);
  }
  for (int k = 0; k < n_keys; ++k) {
    problem.SetParameterLowerBound(x.data(), k, keys_[k].lower);
    problem.SetParameterUpperBound(x.data(), k, keys_[k].upper);
  }

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = settings_.max_iterations;
  options.num_threads = settings_.threads;
  // The law's curves carry the integrator's noise (about 1e-6 relative): a relative change of the
  // cost below 1e-5 is not progress (on the DEM curves the last 1e-4 took 70 s an iteration).
  options.function_tolerance = 1e-5;
  options.parameter_tolerance = 1e-8;
  options.logging_type = ceres::SILENT;
  ProgressLine progress;
  if (settings_.progress) options.callbacks.push_back(&progress);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.termination = summary.message;
  result.optimizer_failed = summary.termination_type == ceres::FAILURE;
  result.values = x;
  if (!result.converged && !result.optimizer_failed) result.warnings.push_back("not converged: " + summary.message);

  // Covariance of the estimate: Ceres gives (JᵀJ)⁻¹ for unit-variance residuals; the residual
  // variance estimated from the fit scales it (the usual nonlinear least-squares estimate).
  const std::size_t dof = result.residual_count > x.size() ? result.residual_count - x.size() : 1;
  result.residual_variance = 2 * result.final_cost / dof;
  result.standard_errors.assign(x.size(), NAN);
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.num_threads = settings_.threads;
  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> block = {{x.data(), x.data()}};
  Eigen::MatrixXd cov(n_keys, n_keys);
  // Ceres's covariance does not survive a Jacobian that cannot be evaluated: check it first.
  double cost_at_end = 0;
  ceres::CRSMatrix jacobian;
  const bool jacobian_ok =
      !result.optimizer_failed &&
      problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost_at_end, nullptr, nullptr, &jacobian);
  if (jacobian_ok && covariance.Compute(block, &problem) &&
      covariance.GetCovarianceBlock(x.data(), x.data(), cov.data())) {
    cov *= result.residual_variance;  // symmetric: row or column order does not matter
    result.correlation.resize(n_keys, n_keys);
    for (int i = 0; i < n_keys; ++i) {
      result.standard_errors[i] = std::sqrt(std::max(cov(i, i), 0.0));
      for (int j = 0; j < n_keys; ++j)
        result.correlation(i, j) = cov(i, j) / std::sqrt(std::max(cov(i, i) * cov(j, j), 1e-300));
    }
    for (int i = 0; i < n_keys; ++i)
      for (int j = i + 1; j < n_keys; ++j)
        if (std::abs(result.correlation(i, j)) > 0.95) {
          std::ostringstream warning;
          warning << "'" << result.keys[i] << "' and '" << result.keys[j] << "' are correlated at "
                  << result.correlation(i, j) << " (beyond 0.95): these tests cannot tell them apart";
          result.warnings.push_back(warning.str());
        }
  } else {
    result.warnings.push_back("the covariance could not be computed (rank-deficient Jacobian: some fitted key "
                              "does not change the curves); standard errors unknown");
  }
  for (int k = 0; k < n_keys; ++k) {
    const double width = keys_[k].upper - keys_[k].lower;
    if (x[k] - keys_[k].lower < 1e-6 * width || keys_[k].upper - x[k] < 1e-6 * width)
      result.warnings.push_back("'" + keys_[k].name + "' ends at a bound: widen it with --bound or fix the key");
  }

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
  result.residual_evaluations = evaluations;
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return result;
}

}  // namespace suffusion::calibration
