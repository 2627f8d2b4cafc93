#pragma once
// The weighted least-squares fit of a Chang–Hicher card to drained triaxials: residuals of the
// stress ratio η = q/p and of the volumetric strain against the axial strain, all tests at once,
// each evaluation running the law through the point driver (material/driver, no subprocess);
// solved by least_squares (Ceres).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calibration_test.hpp"
#include "fit_keys.hpp"
#include "least_squares.hpp"
#include "suffusion/material/card.hpp"
#include "suffusion/material/chang_hicher_parameters.hpp"

namespace suffusion::calibration {

struct FitSettings {
  /// Axial strain per law step. The driver's cost per unit strain is lowest near 2.5e-4 (fewer
  /// steps sub-step more: 100 steps to 10 % cost 3× more than 400 on the seed card).
  double step_strain = 2.5e-4;
  double tolerance = 0;          ///< the law's relative stress error per step; 0 takes the card's
  double volumetric_weight = 1;  ///< weight of the ε_v residuals against the η residuals
  int max_iterations = 100;
  int threads = 1;               ///< tests evaluated in parallel (one residual block each)
  bool progress = false;         ///< one line per iteration on stderr
};

/// The law's drained triaxial at the fit's points of one test.
struct ModelCurve {
  std::vector<double> eta, eps_vol;
  /// The law found no equilibrium before the test's end: the last values are held beyond it.
  bool failed = false;
  double failed_at_axial_strain = 0;
};

struct TestResidual {
  double rms_eta = 0, rms_eps_vol = 0;
  bool model_failed = false;
};

struct FitResult : LeastSquaresResult {
  material::ChangHicherParameters card;
  std::vector<TestResidual> tests;
  std::vector<ModelCurve> curves;  ///< the fitted law at each test's points
};

class FitProblem {
 public:
  /// `start` must already carry the --fix values. The card's state (e0, contact_density) is the
  /// first test's: its e0 and, when the data give it (and contact_density is neither fitted nor
  /// fixed), its N l³/V; otherwise the start card's N l³/V moved to that e0 by Eq. 14.
  FitProblem(std::vector<CalibrationTest> tests, std::vector<FittedKey> keys, std::vector<TiedKey> tied,
             const material::ChangHicherParameters& start, FitSettings settings);

  /// The card with the fitted values `x`, and the same card at one test's initial state.
  material::ChangHicherParameters card_parameters(const double* x) const;
  material::ChangHicherParameters test_parameters(const double* x, std::size_t test) const;

  ModelCurve simulate(const material::ChangHicherParameters& parameters, const CalibrationTest& test) const;

  /// The weighted residuals of one test: K of η, then K of ε_v. Returns false when the law finds
  /// no equilibrium before the test's end: the optimizer then treats the point as infeasible and
  /// shortens its step (holding the last values instead would make a flat, attractive plateau).
  bool residuals(const double* x, std::size_t test, double* out) const;
  std::size_t residuals_per_test(std::size_t test) const { return 2 * tests_[test].eps_axial.size(); }

  FitResult solve() const;

  const std::vector<CalibrationTest>& tests() const { return tests_; }
  const std::vector<FittedKey>& keys() const { return keys_; }
  const std::vector<TiedKey>& tied() const { return tied_; }
  /// The residuals are (model − data) / scale: the largest |η| and |ε_v| over all the data, so
  /// that the two curves weigh alike whatever their units.
  double eta_scale() const { return eta_scale_; }
  double eps_vol_scale() const { return eps_vol_scale_; }
  const FitSettings& settings() const { return settings_; }
  bool contact_density_fitted() const { return contact_density_fitted_; }

 private:
  std::vector<CalibrationTest> tests_;
  std::vector<FittedKey> keys_;
  std::vector<TiedKey> tied_;
  material::ChangHicherParameters card_;
  FitSettings settings_;
  bool contact_density_fitted_ = false;
  double eta_scale_ = 1, eps_vol_scale_ = 1;
};

}  // namespace suffusion::calibration
