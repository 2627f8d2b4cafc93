// Strength reduction on CI-sized meshes: the Griffiths–Lane slope, the cohesionless infinite
// slope (every surface point at the apex of Mohr–Coulomb), and a trial above the factor of safety
// that must fail, not hang.

#include "problem.hpp"
#include "suffusion/fe/simulation.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/gravity.hpp"
#include "suffusion/fe/limit_path.hpp"
#include "suffusion/fe/strength_reduction.hpp"

#include <deal.II/base/conditional_ostream.h>

#include <suffusion/material/mohr_coulomb.hpp>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>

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

/// The points of a path of a summary's entry: (ω, parameter).
std::vector<PathPoint> path_points(const nlohmann::json &entry, const std::string &parameter)
{
  std::vector<PathPoint> points;
  for (const nlohmann::json &point : entry["path"])
    points.push_back({point["omega"].get<double>(), point[parameter].get<double>(), point["work_controlled"]});
  return points;
}

TEST(StrengthReduction, CoarseGriffithsLaneSlopeGivesTheirFactorOfSafetyAsALimitPoint)
{
  Scene scene = Scene::read(SUFFUSION_TEST_SCENES "/griffiths_lane_coarse.prm");
  const std::string folder = output_folder("griffiths_lane");
  const nlohmann::json summary = run_scene(scene, folder, MPI_COMM_WORLD);
  ASSERT_TRUE(summary["fos_initial"].is_number());
  const double fos = summary["fos_initial"];
  EXPECT_GE(fos, 1.30);
  EXPECT_LE(fos, 1.50);  // their FE 1.4, Bishop–Morgenstern 1.38
  const nlohmann::json &entry = summary["fos_at"][0];
  EXPECT_TRUE(entry["limit_reached"].get<bool>());
  // dλ/dω at the path's end has fallen to a thousandth of its first value.
  const std::vector<PathPoint> points = path_points(entry, "lambda");
  ASSERT_GE(points.size(), 4u);
  const auto slope = [&](std::size_t k) {
    return (points[k].parameter - points[k - 1].parameter) / (points[k].work - points[k - 1].work);
  };
  EXPECT_LT(std::abs(slope(points.size() - 1)), 1e-3 * slope(1));
  EXPECT_TRUE(std::filesystem::exists(folder + "/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(folder + "/solution-0000.pvtu"));
  EXPECT_TRUE(std::filesystem::exists(folder + "/mechanism.csv"));

  // The bisection on failed trials brackets the same factor of safety.
  scene.limit_point.method = StabilityMethod::failed_trial;
  const nlohmann::json bisection = run_scene(scene, output_folder("griffiths_lane_bisection"), MPI_COMM_WORLD);
  const double lower = bisection["fos_bracket"][0], upper = bisection["fos_bracket"][1];
  EXPECT_LE(upper - lower, 2 * 0.005 + 1e-12);
  EXPECT_NEAR(fos, bisection["fos_initial"].get<double>(), 0.01);
}

TEST(StrengthReduction, CohesionlessInfiniteSlopeGivesTanPhiOverTanBeta)
{
  const Scene scene = Scene::read(SUFFUSION_SOURCE_DIR "/fe_app/scenes/infinite_slope.prm");
  Scene quiet = scene;
  quiet.output.mechanism_picture = false;
  const nlohmann::json summary = run_scene(quiet, output_folder("infinite_slope"), MPI_COMM_WORLD);
  ASSERT_TRUE(summary["fos_initial"].is_number());
  EXPECT_TRUE(summary["fos_at"][0]["limit_reached"].get<bool>());
  const double exact = std::tan(30 * M_PI / 180) / std::tan(20 * M_PI / 180);
  EXPECT_NEAR(summary["fos_initial"].get<double>(), exact, 0.002);
}

TEST(LimitPath, JudgesMadeUpCurves)
{
  LimitPathControls controls;  // flat slope 1e-3, tolerance 1e-3
  const auto curve = [](const std::function<double(double)> &parameter, int n, double step, double growth) {
    std::vector<PathPoint> points;
    double work = 0;
    for (int k = 0; k < n; ++k, work += step, step *= growth)
      points.push_back({work, parameter(work), true});
    return points;
  };
  // λ = 1.4 − 0.4 e^{−ω}: a plateau at 1.4, reached once the steps move λ by less than 1e-3.
  const auto saturating = [](double w) { return 1.4 - 0.4 * std::exp(-w); };
  const LimitVerdict plateau = judge_path(curve(saturating, 14, 0.1, 1.5), controls);
  EXPECT_TRUE(plateau.reached);
  EXPECT_EQ(plateau.how, "plateau");
  EXPECT_NEAR(plateau.limit, 1.4, 1e-3);
  // The same curve cut short is still rising.
  const LimitVerdict rising = judge_path(curve(saturating, 5, 0.1, 1.5), controls);
  EXPECT_FALSE(rising.reached);
  EXPECT_EQ(rising.how, "still rising");
  // A straight line never reaches a limit, however long.
  EXPECT_FALSE(judge_path(curve([](double w) { return 1 + 0.1 * w; }, 40, 0.1, 1.2), controls).reached);
  // t(ω) with a peak: the limit is the largest t, reported once t has fallen past the tolerance.
  const auto peaked = [](double w) { return 0.5 - (w - 2) * (w - 2) * 0.01; };
  const LimitVerdict peak = judge_path(curve(peaked, 30, 0.2, 1.0), controls);
  EXPECT_TRUE(peak.reached);
  EXPECT_EQ(peak.how, "peak");
  EXPECT_NEAR(peak.limit, 0.5, 1e-12);
  // Two points say nothing yet.
  EXPECT_FALSE(judge_path(curve(saturating, 2, 0.1, 1.0), controls).reached);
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
  ASSERT_TRUE(reduction.limit_reached());
  // Tensile strength only adds to the resistance: no more than the slope with it (≈ 1.40).
  EXPECT_GT(reduction.factor_of_safety(), 1.2);
  EXPECT_LT(reduction.factor_of_safety(), 1.44);
}
