// The equilibrium solver: the elastic gravity column against the exact answer, the assembled
// tangent against finite differences of the residual, and Newton's convergence rate.

#include "problem.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/gravity.hpp"
#include "suffusion/fe/strength_reduction.hpp"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/fe/fe_values.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

using namespace suffusion::fe;

namespace
{
const std::string shipped(const std::string &name)
{
  return SUFFUSION_SOURCE_DIR "/fe_app/scenes/" + name;
}

const std::string test_scene(const std::string &name)
{
  return SUFFUSION_TEST_SCENES "/" + name;
}

/// Gravity on an elastic column with rollers on its sides: the largest errors of σ_v against
/// γ (H − y) and of σ_h / σ_v against ν/(1−ν) (shears against zero), over every quadrature point.
template <int dim>
std::pair<double, double> column_errors(const std::string &file, LinearSolver linear_solver)
{
  Problem<dim> problem(file, linear_solver);
  dealii::ConditionalOStream quiet(std::cout, false);
  if (!apply_gravity(problem.scene, *problem.equilibrium, quiet))
    return {HUGE_VAL, HUGE_VAL};
  const double unit_weight = 20e3, height = 10, poisson = 0.3;
  dealii::FEValues<dim> fe_values(problem.equilibrium->finite_element(), problem.equilibrium->quadrature(),
                                  dealii::update_quadrature_points);
  double worst_vertical = 0, worst_ratio = 0;
  for (const auto &cell : problem.equilibrium->dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
    {
      fe_values.reinit(cell);
      const auto data = problem.equilibrium->point_data(cell);
      for (unsigned int q = 0; q < data.size(); ++q)
      {
        const Vector6 &stress = data[q]->converged->stress();  // compression positive
        const double expected = unit_weight * (height - fe_values.quadrature_point(q)[1]);
        worst_vertical = std::max(worst_vertical, std::abs(stress[1] - expected) / (unit_weight * height));
        for (const unsigned int horizontal : {0u, 2u})
          worst_ratio = std::max(worst_ratio, std::abs(stress[horizontal] / stress[1] - poisson / (1 - poisson)));
        for (unsigned int shear = 3; shear < 6; ++shear)
          worst_ratio = std::max(worst_ratio, std::abs(stress[shear]) / (unit_weight * height));
      }
    }
  return {worst_vertical, worst_ratio};
}
}  // namespace

TEST(GravityColumn, LevelGroundGivesTheExactVerticalAndHorizontalStresses)
{
  // Plane strain: σ_zz = ν (σ_xx + σ_yy) = ν/(1−ν) σ_v as well.
  const auto [vertical, ratio] = column_errors<2>(shipped("k0_column.prm"), LinearSolver::direct);
  EXPECT_LT(vertical, 1e-10);
  EXPECT_LT(ratio, 1e-10);
}

TEST(GravityColumn, ThreeDimensionalColumnIsExactWithTheDirectAndTheMultigridSolver)
{
  for (const LinearSolver solver : {LinearSolver::direct, LinearSolver::gmres_amg})
  {
    const auto [vertical, ratio] = column_errors<3>(test_scene("column_3d.prm"), solver);
    // GMRES stops at a relative residual of 1e-10: the stresses are that exact, not more.
    EXPECT_LT(vertical, 1e-8) << to_string(solver);
    EXPECT_LT(ratio, 1e-8) << to_string(solver);
  }
}

namespace
{
/// A plastic state of the coarse Griffiths–Lane slope: gravity, then a strength-reduced law
/// halfway to equilibrium, so that many points sit on the yield surface or its edges.
struct PlasticSlope : Problem<2>
{
  PlasticSlope() : Problem<2>(test_scene("griffiths_lane_coarse.prm")), reduced(materials.with_strength_reduced(1.3))
  {
    dealii::ConditionalOStream quiet(std::cout, false);
    if (!apply_gravity(scene, *equilibrium, quiet))
      throw std::runtime_error("gravity did not converge");
  }
  MaterialSet reduced;
};

/// A displacement increment that satisfies the constraints: random, scaled to `size`.
Equilibrium<2>::Vector random_increment(const Equilibrium<2> &equilibrium, double size, unsigned int seed)
{
  Equilibrium<2>::Vector vector(equilibrium.locally_owned_dofs(), MPI_COMM_WORLD);
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (const auto dof : equilibrium.locally_owned_dofs())
    vector[dof] = size * uniform(generator);
  vector.compress(dealii::VectorOperation::insert);
  equilibrium.constraints().set_zero(vector);
  return vector;
}
}  // namespace

TEST(Tangent, AssembledTangentMatchesFiniteDifferencesOfTheResidualInAPlasticState)
{
  PlasticSlope slope;
  Equilibrium<2> &equilibrium = *slope.equilibrium;
  const StepRequest request{1.0, &slope.reduced};
  // Converge with the reduced strength (many points yield), then differentiate at a small
  // random increment from there.
  ASSERT_TRUE(equilibrium.solve_step(request).converged);
  equilibrium.accept_step();
  unsigned int points = 0, plastic = 0;
  for (const auto &cell : equilibrium.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &data : equilibrium.point_data(cell))
      {
        ++points;
        plastic += data->converged->plastic_measure() > 0;
      }
  ASSERT_GT(plastic, points / 10) << "too few plastic points for the test to mean anything";
  Equilibrium<2>::Vector base = random_increment(equilibrium, 1e-5, 7);
  ASSERT_TRUE(equilibrium.assemble(request, base, true));
  const auto &matrix = equilibrium.tangent_matrix();
  Equilibrium<2>::Vector direction = random_increment(equilibrium, 1.0, 11), product(direction);
  matrix.vmult(product, direction);

  const double step = 1e-10;
  Equilibrium<2>::Vector plus(base), minus(base);
  plus.add(step, direction);
  minus.add(-step, direction);
  ASSERT_TRUE(equilibrium.assemble(request, plus, false));
  Equilibrium<2>::Vector difference(equilibrium.unbalanced_force());
  ASSERT_TRUE(equilibrium.assemble(request, minus, false));
  difference -= equilibrium.unbalanced_force();
  difference /= 2 * step;
  // The unbalanced force is F_ext − F_int: its derivative is −K.
  difference += product;
  EXPECT_LT(difference.l2_norm() / product.l2_norm(), 1e-5);
}

TEST(Newton, ConvergesQuadraticallyOnAnElastoPlasticStep)
{
  Problem<2> problem(test_scene("griffiths_lane_coarse.prm"));
  Equilibrium<2> &equilibrium = *problem.equilibrium;
  StepOutcome first = equilibrium.solve_step({0.5, &problem.materials});
  ASSERT_TRUE(first.converged);
  equilibrium.accept_step();
  // The second half of the self weight makes the slope yield (the first half is elastic).
  StepOutcome second = equilibrium.solve_step({1.0, &problem.materials});
  ASSERT_TRUE(second.converged);
  ASSERT_GE(second.residuals.size(), 4u) << "the step should need several iterations";
  const auto &r = second.residuals;
  const std::size_t n = r.size();
  std::ostringstream history;
  for (const double value : r)
    history << value << ' ';
  // The last two corrections: each residual at most a constant times the square of the one before.
  EXPECT_LT(r[n - 1], 10 * r[n - 2] * r[n - 2]) << history.str();
  EXPECT_LT(r[n - 2], 10 * r[n - 3] * r[n - 3] + 1e-3 * r[n - 3]) << history.str();
}
