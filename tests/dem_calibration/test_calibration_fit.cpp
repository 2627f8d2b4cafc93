// suffusion-calibrate's fit: curves made by the law itself from a known card are fitted back, and
// with noise added the standard errors cover the true values. A cheap set-up (2×21 planes, 6 %
// axial strain, 12 points per curve) keeps each fit to seconds.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "fit_problem.hpp"
#include "load_tests.hpp"
#include "suffusion/material/chang_hicher_integrator.hpp"
#include "triaxial_curve.hpp"

namespace calibration = suffusion::calibration;
namespace material = suffusion::material;

namespace {

constexpr double axial_strain = 0.06, step_strain = 5e-4;
constexpr int points = 12;
const double confining_stresses[] = {50e3, 100e3, 200e3};

material::ChangHicherParameters true_card() {
  material::ChangHicherParameters card;  // the seed's Table 2
  card.planes = "bazant-oh-21";
  return card;
}

/// The law's drained triaxial at one confining stress, written as the point driver would, with
/// optional Gaussian noise on η and ε_v.
std::string write_curve(double confining, std::mt19937* noise, double eta_noise, double eps_vol_noise) {
  const material::ChangHicherIntegrator law(true_card());
  material::LoadTestOptions options;
  options.p0 = confining;
  options.axial_strain = axial_strain;
  options.steps = static_cast<int>(std::lround(axial_strain / step_strain));
  const material::LoadTestResult run = material::run_load_test(law, "drained-triaxial", options);
  const std::string path = testing::TempDir() + "calibration_curve_" + std::to_string(int(confining)) +
                           (noise ? "_noisy" : "") + ".csv";
  std::ofstream out(path);
  out.precision(12);
  out << "step,eps_axial,eps_vol,p,q,e\n";
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (const material::LoadRecord& r : run.records) {
    const double p = material::mean_stress(r.stress);
    double q = material::deviatoric_stress(r.stress), eps_vol = material::volumetric_strain(r.strain);
    if (noise && r.step > 0) {
      q += eta_noise * p * gauss(*noise);
      eps_vol += eps_vol_noise * gauss(*noise);
    }
    out << r.step << ',' << r.strain[0] << ',' << eps_vol << ',' << p << ',' << q << ',' << r.void_ratio << '\n';
  }
  return path;
}

calibration::FitResult fit(const std::vector<std::string>& files, const material::ChangHicherParameters& start) {
  std::vector<calibration::TriaxialCurve> curves;
  for (const std::string& file : files) curves.push_back(calibration::read_triaxial_curve(file));
  calibration::TestOptions test_options;
  test_options.points = points;
  const std::vector<std::string> keys = calibration::default_fitted_keys();
  const auto fitted = calibration::select_fitted_keys(keys, {}, start);
  const auto tied = calibration::select_tied_keys(calibration::default_tied_keys(), fitted, {});
  calibration::FitSettings settings;
  settings.step_strain = step_strain;
  const calibration::FitProblem problem(calibration::make_calibration_tests(curves, test_options, start.e0), fitted,
                                        tied, start, settings);
  return problem.solve();
}

double value_of(const calibration::FitResult& result, const std::string& key, double* standard_error = nullptr) {
  for (std::size_t k = 0; k < result.keys.size(); ++k)
    if (result.keys[k] == key) {
      if (standard_error) *standard_error = result.standard_errors[k];
      return result.values[k];
    }
  ADD_FAILURE() << key << " not fitted";
  return NAN;
}

}  // namespace

TEST(CalibrationFit, RecoversTheCardFromAStartTwentyPercentOff) {
  std::vector<std::string> files;
  for (double confining : confining_stresses) files.push_back(write_curve(confining, nullptr, 0, 0));
  material::ChangHicherParameters start = true_card();
  start.e_ref *= 1.2;
  start.lambda *= 0.8;
  start.phi_mu_deg *= 1.2;
  start.phi_0_deg = start.phi_mu_deg;
  start.m *= 0.8;
  start.kp_over_kn *= 1.2;
  const calibration::FitResult result = fit(files, start);
  EXPECT_TRUE(result.converged) << result.termination;
  const material::ChangHicherParameters truth = true_card();
  EXPECT_NEAR(value_of(result, "e_ref"), truth.e_ref, 0.02 * truth.e_ref);
  EXPECT_NEAR(value_of(result, "lambda"), truth.lambda, 0.02 * truth.lambda);
  EXPECT_NEAR(value_of(result, "phi_mu_deg"), truth.phi_mu_deg, 0.02 * truth.phi_mu_deg);
  EXPECT_NEAR(value_of(result, "m"), truth.m, 0.02 * truth.m);
  EXPECT_DOUBLE_EQ(result.card.phi_0_deg, result.card.phi_mu_deg);  // the tie
  EXPECT_LT(result.final_cost, 1e-8 * result.initial_cost);
  for (const calibration::TestResidual& test : result.tests) EXPECT_LT(test.rms_eta, 1e-4);
}

TEST(CalibrationFit, StandardErrorsCoverTheTrueValuesUnderNoise) {
  std::mt19937 noise(12345);
  std::vector<std::string> files;
  for (double confining : confining_stresses) files.push_back(write_curve(confining, &noise, 0.01, 2e-4));
  const calibration::FitResult result = fit(files, true_card());
  const material::ChangHicherParameters truth = true_card();
  const std::pair<const char*, double> keys[] = {{"e_ref", truth.e_ref},         {"lambda", truth.lambda},
                                                 {"phi_mu_deg", truth.phi_mu_deg}, {"m", truth.m},
                                                 {"kp_over_kn", truth.kp_over_kn}};
  for (const auto& [key, true_value] : keys) {
    double standard_error = NAN;
    const double value = value_of(result, key, &standard_error);
    ASSERT_TRUE(std::isfinite(standard_error) && standard_error > 0) << key;
    // Three standard errors: a 99.7 % interval when the linearised covariance holds.
    EXPECT_LE(std::abs(value - true_value), 3 * standard_error)
        << key << " = " << value << " +- " << standard_error << ", true " << true_value;
  }
  ASSERT_EQ(result.correlation.rows(), 5);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(result.correlation(k, k), 1.0, 1e-12);
}

TEST(CalibrationFit, ReaderTurnsTensionPositiveFilesAndSkipsRepeatedRows) {
  const std::string path = testing::TempDir() + "calibration_tension_positive.csv";
  std::ofstream(path) << "q,p,eps_vol,eps_axial,porosity,coordination\n"
                         "0,-100000,0,0,0.4,4.5\n"
                         "-60000,-120000,-0.001,-0.01,0.41,4.4\n"
                         "-90000,-130000,0.002,-0.02,0.42,4.3\n"
                         "-90000,-130000,0.002,-0.02,0.42,4.3\n";
  const calibration::TriaxialCurve curve = calibration::read_triaxial_curve(path);
  ASSERT_EQ(curve.eps_axial.size(), 3u);
  EXPECT_TRUE(curve.flipped_strain && curve.flipped_stress);
  EXPECT_DOUBLE_EQ(curve.eps_axial[2], 0.02);
  EXPECT_DOUBLE_EQ(curve.eps_vol[1], 0.001);
  EXPECT_DOUBLE_EQ(curve.q[2], 90000);
  EXPECT_NEAR(curve.confining, 100000, 1e-9);
  EXPECT_NEAR(*curve.void_ratio, 0.4 / 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(*curve.coordination, 4.5);
}
