// One Chang-Hicher element under stress boundary conditions, eroded until it fails, against the
// material-point driver's erosion test (suffusion-point --test erosion, through its library): the
// whole FE path of an erosion scene (suction confinement, a surface pressure ramped by the
// loading stage, fe handed to every point, the erosion stage's step control and failure
// criterion) on a problem whose answer is one material point's.

#include "problem.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/gravity.hpp"
#include "suffusion/fe/strength_reduction.hpp"

#include <deal.II/base/conditional_ostream.h>

#include <gtest/gtest.h>

#include <load_tests.hpp>
#include <suffusion/material/card.hpp>
#include <suffusion/material/chang_hicher_parameters.hpp>

#include <algorithm>
#include <iostream>

using namespace suffusion;

namespace
{
/// The driver's axial and lateral strains at eroded fraction fe, interpolated between its steps.
std::pair<double, double> driver_strains_at(const std::vector<material::LoadRecord> &erosion, double fe)
{
  const auto after = std::find_if(erosion.begin(), erosion.end(),
                                  [fe](const material::LoadRecord &r) { return r.eroded_fraction >= fe; });
  if (after == erosion.begin() || after == erosion.end())
    throw std::out_of_range("fe outside the driver's erosion path");
  const material::LoadRecord &before = *(after - 1);
  const double weight = (fe - before.eroded_fraction) / (after->eroded_fraction - before.eroded_fraction);
  const auto at = [&](int component) {
    return before.strain[component] + weight * (after->strain[component] - before.strain[component]);
  };
  return {at(0), at(1)};
}
}  // namespace

TEST(ErosionElement, StressControlledElementFailsAtThePointDriversErodedFraction)
{
  // The driver: isotropic at 100 kPa, σ1 raised at constant σ3 to η = 0.86, then fe to 10 % in
  // steps of 1e-4 (failure bisected within a step).
  const material::MaterialCard card = material::read_card(SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json");
  const material::ChangHicherIntegrator point_law(card.parameters_as<material::ChangHicherParameters>());
  material::LoadTestOptions options;
  options.eta = 0.86;
  options.fe_max = 0.1;
  options.steps = 1000;
  const material::LoadTestResult reference = material::run_load_test(point_law, "erosion", options);
  ASSERT_TRUE(reference.failed);
  std::vector<material::LoadRecord> loading, erosion;
  for (const material::LoadRecord &record : reference.records)
    (record.stage == "erosion" ? erosion : loading).push_back(record);
  ASSERT_GT(erosion.size(), 100u);

  // The element: the same load by boundary conditions (the scene file says how).
  fe::Problem<3> problem(SUFFUSION_TEST_SCENES "/element_erosion.prm");
  dealii::ConditionalOStream quiet(std::cout, false);
  const auto loading_motion = fe::apply_gravity(problem.scene, *problem.equilibrium, quiet);
  ASSERT_TRUE(loading_motion);
  // The monitor is the corner (1, 1, 1) of a unit cube with rollers through the origin: its
  // displacement is the strain (y axial, x lateral; the laws' strains are compression positive).
  const double axial_loading = -(*loading_motion)[1], lateral_loading = -(*loading_motion)[0];
  EXPECT_NEAR(axial_loading, loading.back().strain[0], 5e-3 * std::abs(loading.back().strain[0]));
  EXPECT_NEAR(lateral_loading, loading.back().strain[1], 5e-3 * std::abs(loading.back().strain[1]));

  const fe::ErosionResult result = fe::erode(problem.scene, *problem.equilibrium, problem.eroded_fraction, quiet,
                                             [](const fe::ErosionRecord &) {}, [](double) {});
  ASSERT_FALSE(result.completed) << "the element should fail before fe = 10 %";
  // fe at failure: the driver's within two of its steps (the element's minimum step is 1e-5 in fe).
  EXPECT_NEAR(result.fe_max, reference.fe_at_failure, 2e-4);
  EXPECT_TRUE(result.runaway) << "a failing element runs away: " << result.reason;

  // The strains on the way, up to 90 % of fe at failure (beyond, they grow without bound).
  unsigned int compared = 0;
  for (const fe::ErosionRecord &record : result.records)
  {
    if (record.fe_max > 0.9 * reference.fe_at_failure)
      continue;
    const auto [axial, lateral] = driver_strains_at(erosion, record.fe_max);
    EXPECT_NEAR(axial_loading - record.monitor[1], axial, 1e-2 * std::abs(axial)) << "fe " << record.fe_max;
    EXPECT_NEAR(lateral_loading - record.monitor[0], lateral, 1e-2 * std::abs(lateral)) << "fe " << record.fe_max;
    ++compared;
  }
  EXPECT_GE(compared, 4u);
  // The erosion strained the element well beyond its loading strain: the comparison is not of
  // the loading stage twice.
  EXPECT_GT(-result.records.back().monitor[1], 2 * axial_loading);

  // Past the last converged step, the work-controlled path with t the unknown: its peak is the
  // element's failure, at the driver's fe.
  const fe::ErosionLimit limit = fe::erode_to_limit(problem.scene, *problem.equilibrium, problem.eroded_fraction,
                                                    result, quiet);
  ASSERT_TRUE(limit.path.verdict.reached) << limit.path.verdict.how;
  EXPECT_NEAR(limit.fe_max, reference.fe_at_failure, 1e-3);
  EXPECT_GE(limit.fe_max, result.fe_max);
}
