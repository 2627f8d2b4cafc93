#pragma once
// The fit of a Chang–Hicher card to scalar targets (scalar_targets.hpp): one residual per
// target, (law − value) / scale, each evaluation running the law through the point driver (no
// subprocess); solved by least_squares (Ceres), like the fit to curves.
#include <string>
#include <vector>

#include "fit_keys.hpp"
#include "least_squares.hpp"
#include "scalar_targets.hpp"
#include "suffusion/material/card.hpp"
#include "suffusion/material/chang_hicher_parameters.hpp"

namespace suffusion::calibration {

struct TargetResidual {
  std::string name;
  double target = 0, scale = 1;
  double start_value = NAN, fitted_value = NAN;  ///< the law's value; NaN where it does not exist
  double residual = NAN;                         ///< (fitted − target) / scale
};

struct TargetFitResult : LeastSquaresResult {
  material::ChangHicherParameters card;
  std::vector<TargetResidual> targets;
};

class TargetFitProblem {
 public:
  /// `start` must already carry the --fix values; `tolerance` 0 keeps the card's.
  TargetFitProblem(TargetSet targets, std::vector<FittedKey> keys, std::vector<TiedKey> tied,
                   const material::ChangHicherParameters& start, double tolerance, LeastSquaresSettings settings);

  material::ChangHicherParameters card_parameters(const double* x) const;
  /// The law's value of target `index` with these parameters (empty: no equilibrium in a run).
  std::optional<double> model_value(const material::ChangHicherParameters& parameters, std::size_t index) const;

  /// Throws InputError when the start card's law cannot compute a target.
  TargetFitResult solve() const;

  const TargetSet& targets() const { return targets_; }
  const std::vector<TiedKey>& tied() const { return tied_; }

 private:
  TargetSet targets_;
  std::vector<FittedKey> keys_;
  std::vector<TiedKey> tied_;
  material::ChangHicherParameters card_;
  LeastSquaresSettings settings_;
};

}  // namespace suffusion::calibration
