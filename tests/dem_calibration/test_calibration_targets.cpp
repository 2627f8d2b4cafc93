// suffusion-calibrate --targets: scalar targets made by the law itself from a known card are
// fitted back from a start 20 % off, and the reader's defaults. A cheap set-up (2×21 planes, the
// degraded angle from three stress ratios) keeps the fit to seconds. Not one ratio: a card 0.1 %
// off can find no equilibrium in the first step of one degraded sample's triaxial (the
// optimizer's derivative would then fail), never in all three.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "scalar_targets.hpp"
#include "suffusion/material/chang_hicher_integrator.hpp"
#include "target_fit_problem.hpp"

namespace calibration = suffusion::calibration;
namespace material = suffusion::material;

namespace {

material::ChangHicherParameters true_card() {
  material::ChangHicherParameters card;  // the seed's Table 2 with softer, fewer contacts
  card.planes = "bazant-oh-21";
  card.contact_density = 1.5;
  card.kp_over_kn = 0.7;
  return card;
}

}  // namespace

TEST(CalibrationTargets, RecoversTheUnprintedKeysFromAStartTwentyPercentOff) {
  // The targets file written from the true card's own figures, read back as a user's would be.
  calibration::TargetSet defaults;
  defaults.degraded_stress_ratios = {0, 0.31, 0.57};
  nlohmann::json targets = nlohmann::json::object();
  const material::ChangHicherIntegrator truth(true_card());
  for (const std::string& name : calibration::target_names()) {
    calibration::ScalarTarget target;
    target.name = name;
    target.kind = static_cast<calibration::TargetKind>(targets.size());
    const std::optional<double> value = calibration::target_value(target, defaults, truth);
    ASSERT_TRUE(value) << name;
    targets[name] = *value;
  }
  const std::string path = testing::TempDir() + "calibration_targets_round_trip.json";
  std::ofstream(path) << nlohmann::json{{"degraded_stress_ratios", defaults.degraded_stress_ratios}, {"targets", targets}}.dump();
  const calibration::TargetSet set = calibration::read_targets(path);
  ASSERT_EQ(set.targets.size(), 4u);

  material::ChangHicherParameters start = true_card();
  start.contact_density *= 1.2;
  start.kp_over_kn *= 0.8;
  const auto keys = calibration::select_fitted_keys({"kp_over_kn", "contact_density"}, {}, start);
  const calibration::TargetFitProblem problem(set, keys, {}, start, 0, {});
  const calibration::TargetFitResult result = problem.solve();
  EXPECT_TRUE(result.converged) << result.termination;
  EXPECT_NEAR(result.card.contact_density, true_card().contact_density, 0.02 * true_card().contact_density);
  EXPECT_NEAR(result.card.kp_over_kn, true_card().kp_over_kn, 0.02 * true_card().kp_over_kn);
  EXPECT_LT(result.final_cost, 1e-6 * result.initial_cost);
  ASSERT_EQ(result.targets.size(), 4u);
  for (const calibration::TargetResidual& target : result.targets) EXPECT_LT(std::abs(target.residual), 1e-3) << target.name;
  for (double standard_error : result.standard_errors) EXPECT_TRUE(std::isfinite(standard_error));
}

TEST(CalibrationTargets, ScalesDefaultToTheTargetsSize) {
  const std::string path = testing::TempDir() + "calibration_targets_scales.json";
  std::ofstream(path) << R"({"targets": {"peak_contraction": 0.004,
                                          "critical_state_ratio": {"value": 0.72, "scale": 0.01},
                                          "envelope_friction_deg": 0}})";
  const calibration::TargetSet set = calibration::read_targets(path);
  ASSERT_EQ(set.targets.size(), 3u);
  // Each target by name: a target missing from the set fails the test instead of skipping it.
  std::map<std::string, double> scales;
  for (const calibration::ScalarTarget& target : set.targets) scales[target.name] = target.scale;
  ASSERT_EQ(scales.size(), 3u);
  EXPECT_DOUBLE_EQ(scales.at("peak_contraction"), 0.004);
  EXPECT_DOUBLE_EQ(scales.at("critical_state_ratio"), 0.01);
  EXPECT_DOUBLE_EQ(scales.at("envelope_friction_deg"), 1.0);
  EXPECT_DOUBLE_EQ(set.p0, 100e3);
  EXPECT_EQ(set.envelope_pressures.size(), 3u);
  EXPECT_EQ(set.degraded_stress_ratios.size(), 7u);
}
