// The rebuilt strength-reduction trials of a run, shared between its reductions (TrialHistory):
// a trial at F for a later erosion time goes on from the trial at F for an earlier one, and an F
// that failed earlier fails again without a solve. That must give the answers of rebuilding every
// trial from the initial state, for fewer Newton iterations.

#include "gold_answers.hpp"
#include "problem.hpp"
#include "suffusion/fe/erosion.hpp"
#include "suffusion/fe/gravity.hpp"
#include "suffusion/fe/strength_reduction.hpp"

#include <deal.II/base/conditional_ostream.h>

#include <gtest/gtest.h>

#include <sstream>
#include <utility>

using namespace suffusion::fe;

namespace
{
unsigned int iterations(const StrengthReductionResult &reduction)
{
  unsigned int sum = 0;
  for (const StrengthReductionTrial &trial : reduction.trials)
    sum += trial.iterations;
  return sum;
}
}  // namespace

TEST(TrialHistory, ReusedTrialsGiveTheFactorsOfSafetyOfRebuiltOnesForFewerIterations)
{
  Problem<2> problem(SUFFUSION_TEST_SCENES "/dike_toe_fos_coarse.prm");
  const Scene &scene = problem.scene;
  Equilibrium<2> &equilibrium = *problem.equilibrium;
  std::ostringstream discarded;
  dealii::ConditionalOStream log(discarded, true);
  const auto gravity = apply_gravity(scene, equilibrium, log);
  ASSERT_TRUE(gravity);

  // Both histories know how far every trial got (a failure that a larger F outlasted goes on
  // with finer steps); only the first keeps the states to go on from.
  TrialHistory<2> history, rebuilt_history(false);
  const ReductionContext<2> reusing{scene, equilibrium, log, gravity->norm(), &problem.eroded_fraction, &history};
  const ReductionContext<2> rebuilding{scene, equilibrium, log, gravity->norm(), &problem.eroded_fraction,
                                       &rebuilt_history};
  const StrengthReductionResult before = reduce_strength(reusing);
  EXPECT_EQ(history.size(), before.trials.size());
  const StrengthReductionResult before_again = reduce_strength(rebuilding);
  EXPECT_EQ(before.lower, before_again.lower);
  EXPECT_EQ(before.upper, before_again.upper);
  std::optional<StrengthReductionResult> reused, rebuilt;
  dealii::Tensor<1, 2> monitor_before, monitor_after;
  const ErosionResult erosion = erode(
    scene, equilibrium, problem.eroded_fraction, log, [](const ErosionRecord &) {}, [&](double time) {
      monitor_before = equilibrium.monitor_displacement();
      reused = reduce_strength(reusing, time);
      rebuilt = reduce_strength(rebuilding, time);
      monitor_after = equilibrium.monitor_displacement();
    });
  ASSERT_TRUE(erosion.completed) << discarded.str();
  ASSERT_TRUE(reused && rebuilt);
  // The erosion goes on from the state the reductions found.
  EXPECT_EQ(monitor_before, monitor_after);

  // The factors of safety before erosion and at t = 0.05 are the committed ones, within a bracket.
  const nlohmann::json gold = gold_files::gold_answers("dike_toe_fos_coarse");
  const double bracket = 2 * scene.strength_reduction.tolerance;
  gold_files::expect_near_gold(before.factor_of_safety(), gold["fos_at"][0]["fos"], bracket, 0, "FoS before erosion");
  gold_files::expect_near_gold(reused->factor_of_safety(), gold["fos_at"][1]["fos"], bracket, 0, "FoS at t = 0.05");

  // One rank, the same steps from the same states: the same numbers, not nearly.
  EXPECT_EQ(reused->lower, rebuilt->lower);
  EXPECT_EQ(reused->upper, rebuilt->upper);
  ASSERT_EQ(reused->trials.size(), rebuilt->trials.size());
  unsigned int continued = 0, failed_before = 0;
  for (std::size_t i = 0; i < reused->trials.size(); ++i)
  {
    const StrengthReductionTrial &a = reused->trials[i], &b = rebuilt->trials[i];
    SCOPED_TRACE("F = " + std::to_string(a.factor));
    EXPECT_EQ(a.factor, b.factor);
    EXPECT_EQ(a.held, b.held);
    EXPECT_EQ(a.time_reached, b.time_reached);  // where a failed trial stopped (none: under gravity)
    EXPECT_EQ(a.outlasted_by, b.outlasted_by);
    EXPECT_NEAR(a.monitor_motion, b.monitor_motion, 1e-12 + 1e-9 * b.monitor_motion);
    EXPECT_FALSE(b.continued_from || b.failed_before);
    if (a.continued_from)
    {
      continued += a.held ? 1 : 0;
      EXPECT_EQ(*a.continued_from, 0.0);
      EXPECT_LT(a.iterations, b.iterations);
    }
    if (a.failed_before)
    {
      ++failed_before;
      EXPECT_FALSE(a.held);
      EXPECT_EQ(a.iterations, 0u);
    }
  }
  EXPECT_GT(continued, 0u) << "no trial went on to t = 0.05 from its state before erosion";
  EXPECT_GT(failed_before, 0u);
  EXPECT_LT(iterations(*reused), iterations(*rebuilt));
}

// How far the trials above a factor got: what tells a failure that a weaker dike outlasted.
TEST(TrialHistory, FurthestAboveIsTheWeakerTrialThatGotFurthest)
{
  using Record = TrialHistory<2>::Record;
  const auto record = [](double factor, double time, bool held, std::optional<double> time_reached) {
    Record r;
    r.factor = factor;
    r.time = time;
    r.held = held;
    r.time_reached = time_reached;
    return r;
  };
  TrialHistory<2> history(false);
  EXPECT_FALSE(history.furthest_above(1.1));
  history.store(record(1.25, 0.0, false, std::nullopt));  // failed under gravity
  ASSERT_TRUE(history.furthest_above(1.1));
  EXPECT_EQ(history.furthest_above(1.1)->second, -1.0);
  history.store(record(1.1875, 0.05, false, 0.03125));    // failed past t = 0.03125
  history.store(record(1.2344, 0.0, true, std::nullopt)); // held under gravity
  EXPECT_EQ(history.furthest_above(1.1)->first, 1.1875);
  EXPECT_EQ(history.furthest_above(1.1)->second, 0.03125);
  EXPECT_EQ(history.furthest_above(1.2)->first, 1.2344);  // above 1.2 the furthest held gravity
  EXPECT_EQ(history.furthest_above(1.2)->second, 0.0);
  EXPECT_FALSE(history.furthest_above(1.25));               // nothing above the largest
  EXPECT_EQ(history.furthest_above(1.2344)->first, 1.25);  // a factor's own record does not count
  history.store(record(1.15, 0.1, true, 0.1));              // held to t = 0.1
  EXPECT_EQ(history.furthest_above(1.1)->first, 1.15);
  EXPECT_EQ(history.furthest_above(1.1)->second, 0.1);
  // Without reused states nothing is gone on from.
  EXPECT_EQ(history.usable(1.15, 0.2, 1.0, 1.0), nullptr);
}

// A weaker trial outlasts a stage only by half a smallest step or more: the 3D bay's F = 1.025
// stopped at t = 0.12500000000000006 where F = 1.05 had stopped at 0.1250000000000001, the same
// time summed from different steps, and went on with finer steps for nothing.
TEST(TrialHistory, OutlastingNeedsHalfASmallestStepMore)
{
  TrialHistory<2> history(false);
  TrialHistory<2>::Record failed;
  failed.factor = 1.05;
  failed.time = 0.3171875;
  failed.time_reached = 0.1250000000000001;
  history.store(std::move(failed));
  EXPECT_FALSE(history.outlasting(1.025, 0.12500000000000006, 1.0 / 1024));
  EXPECT_FALSE(history.outlasting(1.025, 0.125 - 0.4 / 1024, 1.0 / 1024));
  EXPECT_EQ(history.outlasting(1.025, 0.125 - 1.0 / 1024, 1.0 / 1024), 1.05);
  EXPECT_EQ(history.outlasting(1.025, -1.0, 1.0 / 1024), 1.05);  // a gravity failure
  EXPECT_FALSE(history.outlasting(1.05, -1.0, 1.0 / 1024));      // its own record does not count
}
