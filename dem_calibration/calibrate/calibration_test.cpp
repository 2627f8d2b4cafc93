#include "calibration_test.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "input_error.hpp"

namespace suffusion::calibration {

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const std::size_t upper = std::upper_bound(x.begin(), x.end(), at) - x.begin();
  const double weight = (at - x[upper - 1]) / (x[upper] - x[upper - 1]);
  return y[upper - 1] + weight * (y[upper] - y[upper - 1]);
}

std::vector<CalibrationTest> make_calibration_tests(const std::vector<TriaxialCurve>& curves,
                                                    const TestOptions& options, double card_void_ratio) {
  const std::size_t n = curves.size();
  if (!options.confining.empty() && options.confining.size() != n)
    throw InputError("--confining: " + std::to_string(options.confining.size()) + " values for " +
                     std::to_string(n) + " triaxial files");
  if (!options.void_ratio.empty() && options.void_ratio.size() != n)
    throw InputError("--e0: " + std::to_string(options.void_ratio.size()) + " values for " + std::to_string(n) +
                     " triaxial files");
  std::vector<CalibrationTest> tests;
  for (std::size_t t = 0; t < n; ++t) {
    CalibrationTest test;
    test.curve = curves[t];
    const TriaxialCurve& c = test.curve;
    if (!options.confining.empty()) {
      test.confining = options.confining[t];
      test.confining_source = "--confining";
    } else {
      test.confining = c.confining;
      test.confining_source = "median of p - q/3 over the rows";
    }
    if (!(test.confining > 0)) throw InputError(c.source + ": confining stress must be positive");
    if (!options.void_ratio.empty()) {
      test.void_ratio = options.void_ratio[t];
      test.void_ratio_source = "--e0";
    } else if (c.void_ratio) {
      test.void_ratio = *c.void_ratio;
      test.void_ratio_source = c.void_ratio_from_column_e ? "column 'e', first row"
                                                        : "column 'porosity', e = n/(1-n), first row";
    } else {
      test.void_ratio = card_void_ratio;
      test.void_ratio_source = "the start card's e0";
    }
    if (!(test.void_ratio > 0)) throw InputError(c.source + ": initial void ratio must be positive");
    if (options.contact_density_from_data && c.coordination && c.porosity) {
      test.contact_density = 0.5 * *c.coordination * (1 - *c.porosity) * 6 / M_PI / options.grading_cube_ratio;
      test.contact_density_source = "from the data: (z/2)(1-n)(6/pi)/(mean d^3/(mean d)^3), z = " +
                                    std::to_string(*c.coordination) + " and n = " + std::to_string(*c.porosity) +
                                    " (columns 'coordination', 'porosity', first row), mean d^3/(mean d)^3 = " +
                                    std::to_string(options.grading_cube_ratio) + " (--grading-cube-ratio)";
    }

    const double strain_end = c.eps_axial.back();
    std::vector<double> eta(c.p.size());
    for (std::size_t i = 0; i < eta.size(); ++i) eta[i] = c.q[i] / c.p[i];
    for (int j = 1; j <= options.points; ++j) {
      const double at = strain_end * j / options.points;
      test.eps_axial.push_back(at);
      test.eta.push_back(interpolate(c.eps_axial, eta, at));
      test.eps_vol.push_back(interpolate(c.eps_axial, c.eps_vol, at));
    }
    tests.push_back(std::move(test));
  }
  return tests;
}

}  // namespace suffusion::calibration
