#include "target_fit_problem.hpp"

#include <chrono>
#include <cmath>

#include "input_error.hpp"
#include "law_run_budget.hpp"
#include "suffusion/material/chang_hicher_integrator.hpp"

namespace suffusion::calibration {

using material::ChangHicherParameters;

TargetFitProblem::TargetFitProblem(TargetSet targets, std::vector<FittedKey> keys, std::vector<TiedKey> tied,
                                   const ChangHicherParameters& start, double tolerance, LeastSquaresSettings settings)
    : targets_(std::move(targets)), keys_(std::move(keys)), tied_(std::move(tied)), card_(start), settings_(settings) {
  if (tolerance > 0) card_.tolerance = tolerance;
}

ChangHicherParameters TargetFitProblem::card_parameters(const double* x) const {
  return with_fitted_values(card_, keys_, tied_, x);
}

std::optional<double> TargetFitProblem::model_value(const ChangHicherParameters& parameters, std::size_t index) const {
  // The longest run (erosion: 100 loading, 500 erosion and 250 triaxial steps) within the
  // curve fit's per-step budget.
  material::LoadTestOptions limits;
  limits.max_substeps = max_substeps_per_increment;
  limits.max_updates = max_updates_per_step * 850;
  const material::ChangHicherIntegrator law(parameters);
  return target_value(targets_.targets[index], targets_, law, limits);
}

TargetFitResult TargetFitProblem::solve() const {
  const auto clock_start = std::chrono::steady_clock::now();
  std::vector<double> start;
  for (const FittedKey& key : keys_) start.push_back(card_.*key.member);
  const std::size_t n = targets_.targets.size();
  std::vector<double> start_values(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<double> value = model_value(card_, i);
    if (!value)
      throw InputError(targets_.source + ": key 'targets." + targets_.targets[i].name +
                       "': the law with the start card finds no equilibrium in its runs (choose another --start)");
    start_values[i] = *value;
  }
  // One block per target, so that --threads evaluates targets in parallel.
  std::vector<ResidualBlock> blocks;
  for (std::size_t i = 0; i < n; ++i)
    blocks.push_back({1, [this, i](const double* x, double* out) {
                        const std::optional<double> value = model_value(card_parameters(x), i);
                        if (!value) return false;
                        const ScalarTarget& target = targets_.targets[i];
                        out[0] = (*value - target.value) / target.scale;
                        return true;
                      }});
  std::vector<std::string> warnings;
  const std::string degenerate = degeneracy_warning(keys_, tied_);
  if (!degenerate.empty()) warnings.push_back(degenerate);
  TargetFitResult result;
  static_cast<LeastSquaresResult&>(result) = solve_least_squares(keys_, start, blocks, settings_, warnings);
  result.card = card_parameters(result.values.data());
  for (std::size_t i = 0; i < n; ++i) {
    const ScalarTarget& target = targets_.targets[i];
    TargetResidual residual;
    residual.name = target.name;
    residual.target = target.value;
    residual.scale = target.scale;
    residual.start_value = start_values[i];
    const std::optional<double> fitted = model_value(result.card, i);
    if (fitted) {
      residual.fitted_value = *fitted;
      residual.residual = (*fitted - target.value) / target.scale;
    } else {
      result.warnings.push_back("target '" + target.name + "': the fitted law finds no equilibrium in its runs");
    }
    result.targets.push_back(residual);
  }
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return result;
}

}  // namespace suffusion::calibration
