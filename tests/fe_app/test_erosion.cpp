// Erosion stages: the void ratio at every quadrature point follows the solid-volume bookkeeping
// of MODEL.md, 1 + e = (1 + e_s)(V/V_s)/(1 − fe), through gravity loading and erosion; and the
// coarse dike scenes: erosion at the toe fails the dike, erosion under the crest does not.

#include "gold_answers.hpp"
#include "problem.hpp"
#include "suffusion/fe/simulation.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/gravity.hpp"
#include "suffusion/fe/strength_reduction.hpp"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/fe/fe_values.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

using namespace suffusion::fe;

TEST(Erosion, VoidRatioFollowsTheSolidVolumeAtEveryPoint)
{
  Problem<2> problem(SUFFUSION_TEST_SCENES "/column_erosion.prm");
  const Scene &scene = problem.scene;
  Equilibrium<2> &equilibrium = *problem.equilibrium;
  dealii::ConditionalOStream quiet(std::cout, false);
  ASSERT_TRUE(apply_gravity(scene, equilibrium, quiet));

  // e_s: each point's void ratio when erosion starts (after gravity, not the card's e0).
  std::map<const QuadraturePointData *, double> start_void_ratio;
  double gravity_change = 0;
  for (const auto &cell : equilibrium.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &point : equilibrium.point_data(cell))
      {
        start_void_ratio[point.get()] = point->converged->void_ratio();
        gravity_change = std::max(gravity_change, std::abs(point->converged->void_ratio() - 0.631));
      }
  EXPECT_GT(gravity_change, 1e-5) << "gravity should have compressed the column";

  const ErosionResult erosion = erode(scene, equilibrium, problem.eroded_fraction, quiet, [](const ErosionRecord &) {},
                                      [](double) {});
  ASSERT_TRUE(erosion.completed) << erosion.reason;

  // V/V_s from the displacement since erosion started (reset after gravity): exp(tr ε), the
  // law's exact form of its volumetric increments.
  dealii::FEValues<2> fe_values(equilibrium.finite_element(), equilibrium.quadrature(), dealii::update_gradients);
  std::vector<dealii::SymmetricTensor<2, 2>> strain(equilibrium.quadrature().size());
  const dealii::FEValuesExtractors::Vector displacement(0);
  double largest_erosion_change = 0, largest_fe = 0;
  unsigned int checked = 0;
  for (const auto &cell : equilibrium.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
    {
      fe_values.reinit(cell);
      fe_values[displacement].get_function_symmetric_gradients(equilibrium.displacement(), strain);
      const auto points = equilibrium.point_data(cell);
      for (unsigned int q = 0; q < points.size(); ++q)
      {
        const QuadraturePointData &point = *points[q];
        const double fe = 0.04 * (1 + point.position[1] / 4);
        largest_fe = std::max(largest_fe, fe);
        const double e_s = start_void_ratio.at(&point);
        const double expected = (1 + e_s) * std::exp(dealii::trace(strain[q])) / (1 - fe) - 1;
        EXPECT_NEAR(point.converged->void_ratio(), expected, 1e-9) << "y = " << point.position[1];
        // Without the strain the answer would be off by the skeleton's own settlement.
        largest_erosion_change = std::max(largest_erosion_change, std::abs(dealii::trace(strain[q])));
        ++checked;
      }
    }
  EXPECT_EQ(checked, 36u);
  EXPECT_NEAR(erosion.fe_max, largest_fe, 1e-14);
  EXPECT_GT(largest_erosion_change, 1e-6) << "erosion should have strained the column";
}

namespace
{
nlohmann::json run_quietly(const Scene &scene, const std::string &name)
{
  const std::string folder = (std::filesystem::temp_directory_path() / ("suffusion_test_" + name)).string();
  // The run prints its progress: kept out of the test log.
  std::stringstream discarded;
  std::streambuf *const standard_output = std::cout.rdbuf(discarded.rdbuf());
  const nlohmann::json summary = run_scene(scene, folder, MPI_COMM_WORLD);
  std::cout.rdbuf(standard_output);
  return summary;
}

nlohmann::json run_quietly(const std::string &scene_file, const std::string &name)
{
  return run_quietly(Scene::read(scene_file), name);
}

/// The crest's motion in the last trial that held, over its motion under gravity alone.
double held_motion_over_gravity(const nlohmann::json &summary)
{
  double motion = 0;
  for (const auto &trial : summary["fos_at"][0]["trials"])
    if (trial["held"].get<bool>() && trial["factor"].get<double>() == summary["fos_bracket"][0].get<double>())
      motion = trial["monitor_motion"].get<double>();
  const std::vector<double> gravity = summary["monitor_displacement_gravity"];
  return motion / std::hypot(gravity[0], gravity[1]);
}
}  // namespace

TEST(Erosion, ToeDrainEndsTheStrengthReductionOnAMechanism)
{
  // With the toe drain the downstream face has no seepage face, and on this coarse dike with the
  // 2x21-plane card the strength reduction ends on a mechanism: the same bracket whatever the
  // trials' smallest step, and the crest moving far more in the last trial that held than under
  // gravity. Without the drain the highest trial that holds moves it barely more than gravity
  // does (fe_app/docs/validation.md).
  // The trial-history test's coarse dike (its 2x21-plane card at 1e-4), before erosion only,
  // with the phreatic line of fe_app/scenes/toe_drain.prm and a final bracket 0.0625 wide.
  Scene scene = Scene::read(SUFFUSION_TEST_SCENES "/dike_toe_fos_coarse.prm");
  scene.pore_pressure.phreatic_surface = "0, 5; 35, 5; 56, 0; 80, 0";
  scene.erosion.enabled = false;
  scene.strength_reduction.tolerance = 0.05;
  const nlohmann::json three = run_quietly(scene, "toe_drain_3");
  scene.strength_reduction.rebuilt_trial_halvings = 5;
  const nlohmann::json five = run_quietly(scene, "toe_drain_5");
  ASSERT_TRUE(three.contains("fos_bracket")) << three.dump(2);
  ASSERT_TRUE(five.contains("fos_bracket")) << five.dump(2);
  EXPECT_EQ(three["fos_bracket"], five["fos_bracket"]);
  EXPECT_GE(three["fos_initial"].get<double>(), 1.5);
  EXPECT_GT(held_motion_over_gravity(three), 1.6);
  EXPECT_GT(held_motion_over_gravity(five), 1.6);
}

TEST(Erosion, CoarseDikeHoldsLongerUnderCrestErosionThanUnderToeErosion)
{
  // The seed's conclusion at the scale of the structure: where q/p is high (the downstream toe)
  // the eroded zone loses equilibrium at a few per cent of fe; under the crest (low q/p) the same
  // history only settles the dike, far beyond that.
  const nlohmann::json toe = run_quietly(SUFFUSION_TEST_SCENES "/dike_toe_coarse.prm", "toe");
  const nlohmann::json crest = run_quietly(SUFFUSION_TEST_SCENES "/dike_crest_coarse.prm", "crest");
  ASSERT_TRUE(toe.contains("erosion")) << toe.dump(2);
  ASSERT_TRUE(crest.contains("erosion")) << crest.dump(2);
  const double toe_reached = toe["erosion"]["fe_max_reached"].get<double>();
  const double crest_reached = crest["erosion"]["fe_max_reached"].get<double>();
  EXPECT_FALSE(toe["erosion"]["completed"].get<bool>());
  EXPECT_GE(toe_reached, 0.01);
  EXPECT_LE(toe_reached, 0.10);
  EXPECT_GE(crest_reached, toe_reached + 0.03);
  // The crest zone settles the crest (the monitor), by more than a tenth of a millimetre.
  EXPECT_LT(crest["erosion"]["monitor_displacement"][1].get<double>(), -1e-4);
  // And both answers are the committed ones.
  gold_files::expect_gold_answers(toe, "dike_toe_coarse", 0);
  gold_files::expect_gold_answers(crest, "dike_crest_coarse", 0);
}
