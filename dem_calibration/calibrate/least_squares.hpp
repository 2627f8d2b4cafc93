#pragma once
// The bounded nonlinear least-squares solve that both fits share (curves and scalar targets):
// Ceres's Levenberg–Marquardt over the fitted keys, central numeric derivatives, the covariance
// scaled by the residual variance, and the warnings about it (correlated pairs, keys at a bound,
// no convergence).
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fit_keys.hpp"

namespace suffusion::calibration {

/// One residual block: `count` residuals of the keys' values. `evaluate` returns false where the
/// law finds no equilibrium (the optimizer then treats the point as infeasible and shortens its
/// step); it is called from several threads at once when the settings ask for threads.
struct ResidualBlock {
  std::size_t count = 0;
  std::function<bool(const double* x, double* residuals)> evaluate;
};

struct LeastSquaresSettings {
  int max_iterations = 100;
  int threads = 1;        ///< residual blocks evaluated in parallel
  bool progress = false;  ///< one line per iteration on stderr
};

struct LeastSquaresResult {
  std::vector<std::string> keys;
  std::vector<double> start, values, lower, upper;
  std::vector<double> standard_errors;  ///< NaN when the covariance could not be computed
  Eigen::MatrixXd correlation;          ///< empty when the covariance could not be computed
  double initial_cost = 0, final_cost = 0;  ///< ½ Σ r² of the weighted residuals
  double residual_variance = 0;  ///< 2 cost / (residuals − keys): scales the covariance; NaN without a spare residual
  int iterations = 0;
  bool converged = false;
  bool optimizer_failed = false;  ///< Ceres gave up (not a mere iteration limit)
  std::string termination;
  long residual_evaluations = 0;  ///< block evaluations (law runs for a curve fit)
  std::size_t residual_count = 0;
  double wall_seconds = 0;  ///< left to the caller: its whole fit, the final runs included
  std::vector<std::string> warnings;
};

/// Minimises ½ Σ r² over the keys from `start` (one value per key, inside its bounds); `prefix`
/// warnings are put first in the result's.
LeastSquaresResult solve_least_squares(const std::vector<FittedKey>& keys, const std::vector<double>& start,
                                       const std::vector<ResidualBlock>& blocks, const LeastSquaresSettings& settings,
                                       std::vector<std::string> prefix_warnings = {});

}  // namespace suffusion::calibration
