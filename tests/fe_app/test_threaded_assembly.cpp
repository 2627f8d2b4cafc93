// The assembly shares a rank's cells among its threads (WorkStream), the cells added in their
// order. With one thread, two and three the Chang–Hicher dike's residual and tangent must be the
// same to the last bit, however the cells fall to the threads. (With deal.II's degree-1 mapping
// one thread differed by round-off: its FEValues reused a cell's mapping data for the translated
// next cell, which on several threads often runs elsewhere; near a limit state that round-off
// decided a strength-reduction trial, and the factor of safety moved by a bracket.)

#include "problem.hpp"

#include <deal.II/base/multithread_info.h>

#include <gtest/gtest.h>

using namespace suffusion::fe;

namespace
{
/// The dike half-way under its self weight (converged on one thread), then an assembly at twice
/// the last step's increment on `threads` threads. Returns the residual and the tangent's action
/// on the residual.
std::pair<Equilibrium<2>::Vector, Equilibrium<2>::Vector> assembled_on(unsigned int threads)
{
  Problem<2> problem(SUFFUSION_TEST_SCENES "/dike_gravity.prm");
  Equilibrium<2> &equilibrium = *problem.equilibrium;
  dealii::MultithreadInfo::set_thread_limit(1);
  for (const double fraction : {0.25, 0.5})
  {
    EXPECT_TRUE(equilibrium.solve_step({fraction, &problem.materials}).converged);
    equilibrium.accept_step();
  }
  Equilibrium<2>::Vector increment(equilibrium.last_accepted_increment());
  increment *= 2;
  dealii::MultithreadInfo::set_thread_limit(threads);
  EXPECT_EQ(dealii::MultithreadInfo::n_threads(), threads);
  EXPECT_TRUE(equilibrium.assemble({1.0, &problem.materials}, increment, true));
  dealii::MultithreadInfo::set_thread_limit(1);
  Equilibrium<2>::Vector residual(equilibrium.unbalanced_force()), product(residual);
  equilibrium.tangent_matrix().vmult(product, residual);
  return {residual, product};
}

double difference(const Equilibrium<2>::Vector &a, const Equilibrium<2>::Vector &b)
{
  Equilibrium<2>::Vector d(a);
  d -= b;
  return d.linfty_norm();
}
}  // namespace

TEST(ThreadedAssembly, AnyNumberOfThreadsGivesTheSameResidualAndTangent)
{
  const auto [residual_one, product_one] = assembled_on(1);
  const auto [residual_two, product_two] = assembled_on(2);
  const auto [residual_three, product_three] = assembled_on(3);
  ASSERT_GT(residual_one.linfty_norm(), 0);
  EXPECT_EQ(difference(residual_one, residual_two), 0.0);
  EXPECT_EQ(difference(product_one, product_two), 0.0);
  EXPECT_EQ(difference(residual_two, residual_three), 0.0);
  EXPECT_EQ(difference(product_two, product_three), 0.0);
}
