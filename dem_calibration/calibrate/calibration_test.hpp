#pragma once
// One drained triaxial as the fit sees it: the curve resampled at the fit's points, the test's
// confining stress and initial void ratio, and where each came from (data or options).
#include <optional>
#include <string>
#include <vector>

#include "triaxial_curve.hpp"

namespace suffusion::calibration {

struct CalibrationTest {
  TriaxialCurve curve;
  double confining = 0;   ///< σ3 [Pa]
  double void_ratio = 0;  ///< e0 of the test, at the confining stress
  std::string confining_source, void_ratio_source;
  /// N l³/V of the sample from its coordination z and porosity n:
  /// (z/2)(1 − n)(6/π) / (mean d³ / (mean d)³), when the data have both columns.
  std::optional<double> contact_density;
  std::string contact_density_source;  ///< the formula and the grading ratio used, when derived
  /// The fit's points: axial strains ε_max j/K (j = 1..K) and the data interpolated there.
  std::vector<double> eps_axial, eta, eps_vol;
};

/// What the command line may impose on the tests, one value per test (empty: from the data).
struct TestOptions {
  std::vector<double> confining, void_ratio;
  int points = 50;                 ///< K, points per curve
  double grading_cube_ratio = 1.25;  ///< mean d³ / (mean d)³ of the grains
  bool contact_density_from_data = true;
};

/// Builds the tests from the curves; a test with no void ratio in the data or the options takes
/// `card_void_ratio`. Throws InputError when an option list does not have one value per test.
std::vector<CalibrationTest> make_calibration_tests(const std::vector<TriaxialCurve>& curves,
                                                    const TestOptions& options, double card_void_ratio);

/// Linear interpolation of y(x) at `at` (x increasing); held at the ends outside the range.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at);

}  // namespace suffusion::calibration
