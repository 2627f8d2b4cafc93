#include "least_squares.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <ceres/ceres.h>

namespace suffusion::calibration {
namespace {

/// The law's responses are smooth in the parameters only to the integrator's tolerance (its
/// sub-step choice jumps), so the derivative step must be far above that noise: at the default
/// 1e-6 a relative step of 1e-3 keeps the noise in the Jacobian near 1e-3 of its size while the
/// central difference's own error (h²) stays below it.
constexpr double relative_step = 1e-3;

/// One residual block for Ceres; a non-finite residual counts as an infeasible point.
class BlockCost {
 public:
  BlockCost(const ResidualBlock& block, std::atomic<long>& evaluations) : block_(block), evaluations_(evaluations) {}
  bool operator()(double const* const* parameters, double* residuals) const {
    ++evaluations_;
    if (!block_.evaluate(parameters[0], residuals)) return false;
    for (std::size_t i = 0; i < block_.count; ++i)
      if (!std::isfinite(residuals[i])) return false;
    return true;
  }

 private:
  const ResidualBlock& block_;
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

}  // namespace

LeastSquaresResult solve_least_squares(const std::vector<FittedKey>& keys, const std::vector<double>& start,
                                       const std::vector<ResidualBlock>& blocks, const LeastSquaresSettings& settings,
                                       std::vector<std::string> prefix_warnings) {
  LeastSquaresResult result;
  result.warnings = std::move(prefix_warnings);
  std::vector<double> x = start;
  for (const FittedKey& key : keys) {
    result.keys.push_back(key.name);
    result.lower.push_back(key.lower);
    result.upper.push_back(key.upper);
  }
  result.start = x;
  const int n_keys = static_cast<int>(x.size());

  std::atomic<long> evaluations{0};
  ceres::Problem problem;
  ceres::NumericDiffOptions differences;
  differences.relative_step_size = relative_step;
  for (const ResidualBlock& block : blocks) {
    auto* cost = new ceres::DynamicNumericDiffCostFunction<BlockCost, ceres::CENTRAL>(
        new BlockCost(block, evaluations), ceres::TAKE_OWNERSHIP, differences);
    cost->AddParameterBlock(n_keys);
    cost->SetNumResiduals(static_cast<int>(block.count));
    problem.AddResidualBlock(cost, nullptr, x.data());
    result.residual_count += block.count;
  }
  for (int k = 0; k < n_keys; ++k) {
    problem.SetParameterLowerBound(x.data(), k, keys[k].lower);
    problem.SetParameterUpperBound(x.data(), k, keys[k].upper);
  }

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = settings.max_iterations;
  options.num_threads = settings.threads;
  // The law's responses carry the integrator's noise (about 1e-6 relative): a relative change of
  // the cost below 1e-5 is not progress (on the DEM curves the last 1e-4 took 70 s an iteration).
  options.function_tolerance = 1e-5;
  options.parameter_tolerance = 1e-8;
  options.logging_type = ceres::SILENT;
  ProgressLine progress;
  if (settings.progress) options.callbacks.push_back(&progress);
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
  // variance estimated from the fit scales it (the usual nonlinear least-squares estimate), which
  // needs more residuals than keys.
  const bool has_spare_residuals = result.residual_count > x.size();
  result.residual_variance = has_spare_residuals ? 2 * result.final_cost / (result.residual_count - x.size()) : NAN;
  result.standard_errors.assign(x.size(), NAN);
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.num_threads = settings.threads;
  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> block = {{x.data(), x.data()}};
  Eigen::MatrixXd cov(n_keys, n_keys);
  // Ceres's covariance does not survive a Jacobian that cannot be evaluated: check it first.
  double cost_at_end = 0;
  ceres::CRSMatrix jacobian;
  const bool jacobian_ok =
      !result.optimizer_failed &&
      problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost_at_end, nullptr, nullptr, &jacobian);
  if (!has_spare_residuals) {
    result.warnings.push_back("as many keys as residuals: no residual variance, standard errors unknown");
  } else if (jacobian_ok && covariance.Compute(block, &problem) &&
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
                  << result.correlation(i, j) << " (beyond 0.95): these data cannot tell them apart";
          result.warnings.push_back(warning.str());
        }
  } else {
    result.warnings.push_back("the covariance could not be computed (rank-deficient Jacobian: some fitted key "
                              "does not change the residuals); standard errors unknown");
  }
  for (int k = 0; k < n_keys; ++k) {
    const double width = keys[k].upper - keys[k].lower;
    if (x[k] - keys[k].lower < 1e-6 * width || keys[k].upper - x[k] < 1e-6 * width)
      result.warnings.push_back("'" + keys[k].name + "' ends at a bound: widen it with --bound or fix the key");
  }
  result.residual_evaluations = evaluations;
  return result;
}

}  // namespace suffusion::calibration
