// Strength reduction on CI-sized meshes: the Griffiths–Lane slope, the cohesionless infinite
// slope (every surface point at the apex of Mohr–Coulomb), and a trial above the factor of safety
// that must fail, not hang.

#include "problem.hpp"
#include "suffusion/fe/simulation.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/gravity.hpp"
#include "suffusion/fe/strength_reduction.hpp"

#include <deal.II/base/conditional_ostream.h>

#include <suffusion/material/mohr_coulomb.hpp>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

using namespace suffusion::fe;

namespace
{
/// A test scene after gravity loading.
struct LoadedSlope : Problem<2>
{
  explicit LoadedSlope(const std::string &name) : Problem<2>(SUFFUSION_TEST_SCENES "/" + name)
  {
    dealii::ConditionalOStream quiet(std::cout, false);
    gravity = apply_gravity(scene, *equilibrium, quiet);
  }
  std::optional<dealii::Tensor<1, 2>> gravity;
};

std::string output_folder(const std::string &name)
{
  const std::string folder = testing::TempDir() + "suffusion_fe_" + name;
  std::filesystem::remove_all(folder);
  return folder;
}
}  // namespace

TEST(StrengthReduction, CoarseGriffithsLaneSlopeGivesTheirFactorOfSafety)
{
  const Scene scene = Scene::read(SUFFUSION_TEST_SCENES "/griffiths_lane_coarse.prm");
  const std::string folder = output_folder("griffiths_lane");
  const nlohmann::json summary = run_scene(scene, folder, MPI_COMM_WORLD);
  ASSERT_TRUE(summary["fos_initial"].is_number());
  const double fos = summary["fos_initial"];
  EXPECT_GE(fos, 1.30);
  EXPECT_LE(fos, 1.50);  // their FE 1.4, Bishop–Morgenstern 1.38
  const double lower = summary["fos_bracket"][0], upper = summary["fos_bracket"][1];
  EXPECT_LE(upper - lower, 2 * 0.005 + 1e-12);
  EXPECT_TRUE(std::filesystem::exists(folder + "/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(folder + "/solution-0000.pvtu"));
  EXPECT_TRUE(std::filesystem::exists(folder + "/mechanism.csv"));
}

TEST(StrengthReduction, CohesionlessInfiniteSlopeGivesTanPhiOverTanBeta)
{
  const Scene scene = Scene::read(SUFFUSION_SOURCE_DIR "/fe_app/scenes/infinite_slope.prm");
  Scene quiet = scene;
  quiet.output.mechanism_picture = false;
  const nlohmann::json summary = run_scene(quiet, output_folder("infinite_slope"), MPI_COMM_WORLD);
  ASSERT_TRUE(summary["fos_initial"].is_number());
  const double exact = std::tan(30 * M_PI / 180) / std::tan(20 * M_PI / 180);
  EXPECT_NEAR(summary["fos_initial"].get<double>(), exact, 0.005 + 1e-9);
}

TEST(StrengthReduction, TrialAboveTheFactorOfSafetyFailsWithoutHanging)
{
  LoadedSlope slope("griffiths_lane_coarse.prm");
  ASSERT_TRUE(slope.gravity);
  const Scene &scene = slope.scene;
  const MaterialSet &materials = slope.materials;
  Equilibrium<2> &equilibrium = *slope.equilibrium;

  // F = 1.45 lies above the slope's factor of safety (≈ 1.40): the trial must stop on its own
  // minimum step, with the equilibrium it had reached below the factor of safety.
  const auto start = std::chrono::steady_clock::now();
  const ContinuationResult result = continue_parameter(
    1.0, 1.45, 0.45, 0.0025, HUGE_VAL, scene.solver.maximum_iterations / 4, [&](double factor, double extrapolation) {
      const MaterialSet reduced = materials.with_strength_reduced(factor);
      StepOutcome outcome = equilibrium.solve_step({1.0, &reduced}, extrapolation);
      if (outcome.converged)
        equilibrium.accept_step();
      return outcome;
    });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_FALSE(result.reached);
  EXPECT_GT(result.value, 1.30);
  EXPECT_LT(result.value, 1.45);
  EXPECT_LT(result.failed_at - result.value, 0.005);
  EXPECT_LT(seconds, 60);
}

TEST(Newton, GivesUpOnAStalledStepAfterTheStallIterations)
{
  // F = 1.8 lies far above the slope's factor of safety: no equilibrium, Newton cannot converge.
  LoadedSlope slope("griffiths_lane_coarse.prm");
  ASSERT_TRUE(slope.gravity);
  const MaterialSet reduced = slope.materials.with_strength_reduced(1.8);
  const StepOutcome ceiling = slope.equilibrium->solve_step({1.0, &reduced});
  ASSERT_FALSE(ceiling.converged);
  EXPECT_EQ(ceiling.reason, "no convergence in 30 iterations");

  slope.scene.solver.stall_iterations = 4;
  const StepOutcome stalled = slope.equilibrium->solve_step({1.0, &reduced});
  EXPECT_FALSE(stalled.converged);
  EXPECT_EQ(stalled.reason, "no progress in 4 iterations");
  ASSERT_GE(stalled.residuals.size(), 5u);
  // The same iterates as without the detector, up to where it stopped: the last four did not
  // go below the smallest residual before them.
  const std::vector<double> &residuals = stalled.residuals;
  for (std::size_t k = 0; k < residuals.size(); ++k)
    EXPECT_EQ(residuals[k], ceiling.residuals[k]) << "iterate " << k;
  const double best_before = *std::min_element(residuals.begin(), residuals.end() - 4);
  EXPECT_GE(*std::min_element(residuals.end() - 4, residuals.end()), best_before);
  EXPECT_LT(stalled.iterations, ceiling.iterations);
}

TEST(HardCases, SlopeWithoutTensileStrengthOpensAtTheCrestAndStillHasAFactorOfSafety)
{
  LoadedSlope slope("griffiths_lane_tension_cutoff.prm");
  ASSERT_TRUE(slope.gravity);
  const Scene &scene = slope.scene;
  Equilibrium<2> &equilibrium = *slope.equilibrium;
  const auto &gravity = slope.gravity;
  dealii::ConditionalOStream quiet(std::cout, false);

  // Gravity alone already pulls points near the crest onto the cut-off (zero confinement).
  unsigned int on_cutoff = 0;
  for (const auto &cell : equilibrium.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &data : equilibrium.point_data(cell))
      {
        const auto &state = dynamic_cast<const suffusion::material::MohrCoulombState &>(*data->converged);
        if (state.last_return() == suffusion::material::MohrCoulombReturn::tension_cutoff)
        {
          ++on_cutoff;
          // No principal stress is tensile there (compression positive).
          const Eigen::SelfAdjointEigenSolver<suffusion::material::Matrix3> principal(
            suffusion::material::stress_tensor(state.stress()));
          EXPECT_GE(principal.eigenvalues().minCoeff(), -1e-6 * 20e3);
        }
      }
  EXPECT_GT(on_cutoff, 0u);

  const StrengthReductionResult reduction = reduce_strength(ReductionContext<2>{scene, equilibrium, quiet, gravity->norm()});
  ASSERT_TRUE(reduction.upper);
  // Tensile strength only adds to the resistance: no more than the slope with it (≈ 1.40).
  EXPECT_GT(reduction.factor_of_safety(), 1.2);
  EXPECT_LT(reduction.factor_of_safety(), 1.44);
}
