// The hard cases of MODEL.md: the integrator survives them, or says it cannot, never garbage.

#include "load_tests.hpp"
#include "suffusion/material/card.hpp"
#include "suffusion/material/chang_hicher_parameters.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <random>
#include <thread>

using namespace suffusion::material;

namespace
{
const ChangHicherParameters seed{};

Vector6 isotropic(double p) { return (Vector6() << p, p, p, 0, 0, 0).finished(); }

/// The state after drained loading to η at 100 kPa (stress-controlled, as the erosion test).
ChangHicherPointState loaded_to(const ChangHicherIntegrator &law, double eta)
{
  MaterialPoint point(law, law.initial_state(isotropic(100e3), seed.e0));
  const double axial = 100e3 * (3 + 2 * eta) / (3 - eta);
  for (int i = 1; i <= 50; ++i)
  {
    ControlledStep step;
    step.stress_controlled = {true, true, true, false, false, false};
    step.stress_end << 100e3 + (axial - 100e3) * i / 50, 100e3, 100e3, 0, 0, 0;
    EXPECT_TRUE(point.apply(step));
  }
  return point.state();
}

/// Every plane strictly below its asymptote, every number finite.
void expect_admissible(const ChangHicherIntegrator &law, const ChangHicherPointState &state)
{
  EXPECT_TRUE(state.stress.allFinite());
  EXPECT_TRUE(std::isfinite(state.void_ratio));
  EXPECT_LT(law.max_mobilised_ratio(state), 1.0);
}
}  // namespace

TEST(HardCases, ExtensionAtTheSurfaceOpensThePointInsteadOfTension)
{
  // p' → 0: a small stress and a strain that pulls the grains apart.
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState start = law.initial_state(isotropic(50.0), seed.e0);
  ChangHicherPointState end;
  Matrix6 tangent;
  const IntegrationReport report =
    law.integrate_substepped(start, (Vector6() << -1e-3, -1e-3, -1e-3, 0, 0, 0).finished(), 0.0, end, &tangent);
  ASSERT_EQ(report.status, IntegrationStatus::ok);
  EXPECT_TRUE(report.tension_cutoff);
  EXPECT_EQ(end.stress, Vector6::Zero());  // no tension
  EXPECT_TRUE(tangent.allFinite());
  // From the open state, compression is carried again.
  ChangHicherPointState again;
  ASSERT_EQ(law.integrate_substepped(end, (Vector6() << 1e-4, 1e-4, 1e-4, 0, 0, 0).finished(), 0.0, again, nullptr).status,
            IntegrationStatus::ok);
  EXPECT_GT(mean_stress(again.stress), 0);
  expect_admissible(law, again);
}

TEST(HardCases, ShearAtZeroConfinementOpensThePoint)
{
  // The crest of a cohesionless dike: from zero stress, an in-plane shear with no volume change
  // cannot be carried by any admissible stress: the point opens (before: refused as no
  // equilibrium, which stalled every gravity step of an FE dike).
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState start = law.initial_state(Vector6::Zero(), seed.e0);
  ChangHicherPointState end;
  Matrix6 tangent;
  const IntegrationReport report =
    law.integrate_substepped(start, (Vector6() << 1.001e-5, -1e-5, 0, 2e-5, 0, 0).finished(), 0.0, end, &tangent);
  ASSERT_EQ(report.status, IntegrationStatus::ok);
  EXPECT_TRUE(report.tension_cutoff);
  EXPECT_EQ(end.stress, Vector6::Zero());
  EXPECT_TRUE(tangent.allFinite());
  // The same shear under confinement is carried, not opened.
  const ChangHicherPointState confined = law.initial_state(isotropic(100e3), seed.e0);
  const IntegrationReport carried =
    law.integrate_substepped(confined, (Vector6() << 1e-5, -1e-5, 0, 2e-5, 0, 0).finished(), 0.0, end, &tangent);
  ASSERT_EQ(carried.status, IntegrationStatus::ok);
  EXPECT_FALSE(carried.tension_cutoff);
  expect_admissible(law, end);
}

TEST(HardCases, GravityStartsFromZeroStress)
{
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState start = law.initial_state(Vector6::Zero(), seed.e0);
  ChangHicherPointState end;
  Matrix6 tangent;
  // One-dimensional compression from nothing, as the first gravity increment of an FE run.
  ASSERT_EQ(law.integrate_substepped(start, (Vector6() << 1e-5, 0, 0, 0, 0, 0).finished(), 0.0, end, &tangent).status,
            IntegrationStatus::ok);
  EXPECT_GT(end.stress[0], 0);
  EXPECT_GT(end.stress[1], 0);
  expect_admissible(law, end);
}

TEST(HardCases, ShearBeyondTheAsymptoteIsRefusedNotReturned)
{
  // A shear strain so large that, at constant volume and p' ~ 1 kPa, no admissible stress
  // exists within the sub-step budget: either an admissible state or a refusal.
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState start = law.initial_state(isotropic(1e3), seed.e0);
  ChangHicherPointState end;
  IntegrationOptions options;
  options.max_substeps = 50;
  const IntegrationReport report =
    law.integrate_substepped(start, (Vector6() << 0.05, -0.05, 0, 0.05, 0, 0).finished(), 0.0, end, nullptr, options);
  if (report.status == IntegrationStatus::ok)
    expect_admissible(law, end);
  else
    EXPECT_EQ(report.status, IntegrationStatus::failed);
}

TEST(HardCases, HundredTimesTheUsualIncrementSubsteps)
{
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState start = loaded_to(law, 0.5);
  const Vector6 usual = (Vector6() << 5e-4, -5e-5, -5e-5, 0, 0, 0).finished();
  ChangHicherPointState big, fine = start, next;
  const IntegrationReport report = law.integrate_substepped(start, 100 * usual, 0.0, big, nullptr);
  ASSERT_EQ(report.status, IntegrationStatus::ok);
  EXPECT_GT(report.substeps, 1);
  for (int i = 0; i < 100; ++i)
  {
    ASSERT_EQ(law.integrate_substepped(fine, usual, 0.0, next, nullptr).status, IntegrationStatus::ok);
    fine = next;
  }
  // The same end within the accumulated tolerance of both integrations.
  EXPECT_LT((big.stress - fine.stress).norm() / fine.stress.norm(), 1e-4);
  expect_admissible(law, big);
  // And the one-step integrator alone refuses it rather than returning a large error.
  EXPECT_EQ(law.integrate(start, 100 * usual, 0.0, next, nullptr).status, IntegrationStatus::needs_smaller_step);
}

TEST(HardCases, UnloadingIsElasticAndReloadingRejoinsTheCurve)
{
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState loaded = loaded_to(law, 0.7);
  // Unloading the axial stress: the planes' sliding must not change.
  MaterialPoint point(law, loaded);
  ControlledStep down;
  down.stress_controlled = {true, true, true, false, false, false};
  down.stress_end << 120e3, 100e3, 100e3, 0, 0, 0;
  ASSERT_TRUE(point.apply(down));
  // Exactly, on every plane that carries shear. The planes that carry none in exact arithmetic
  // (axial symmetry) keep a round-off shear and a sliding of 1e-26 to 1e-19 (against 1e-7 on
  // the others), which moves with the round-off of the end stress.
  const double largest = *std::max_element(loaded.sliding.begin(), loaded.sliding.end());
  for (int k = 0; k < law.n_planes(); ++k)
    if (loaded.sliding[k] > 1e-12 * largest)
      EXPECT_EQ(point.state().sliding[k], loaded.sliding[k]);
    else
      EXPECT_LE(point.state().sliding[k], 1e-12 * largest);
  // Reloading to the same stress returns to the same sliding (the hyperbola is a memory).
  ControlledStep up = down;
  up.stress_end = loaded.stress;
  ASSERT_TRUE(point.apply(up));
  for (int k = 0; k < law.n_planes(); ++k)
    EXPECT_NEAR(point.state().sliding[k], loaded.sliding[k], 1e-9 * (loaded.sliding[k] + 1e-12));
}

TEST(HardCases, OnePercentErosionJumpInOneStep)
{
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState start = loaded_to(law, 0.57);
  ChangHicherPointState jump;
  ASSERT_EQ(law.integrate_substepped(start, Vector6::Zero(), 0.01, jump, nullptr).status, IntegrationStatus::ok);
  expect_admissible(law, jump);
  // The void ratio carries exactly the extracted volume at constant volume (Eq. 19).
  EXPECT_NEAR(jump.void_ratio, 0.01 * (1 + start.void_ratio) / 0.99 + start.void_ratio, 1e-12);
  // At zero strain the stress drops instead of the strain growing: fewer contacts, less friction.
  EXPECT_LT(jump.stress[0], start.stress[0]);
}

TEST(HardCases, ErosionNearFailureAboveTheCriticalStateRatio)
{
  // η = 0.86 fails near fe ≈ 3 %: stepping right up to it in 0.1 % steps at constant stress
  // either reaches equilibrium or reports no equilibrium, and never returns a broken state.
  const ChangHicherIntegrator law(seed);
  MaterialPoint point(law, loaded_to(law, 0.86));
  const Vector6 stress = point.state().stress;
  bool failed = false;
  for (int i = 1; i <= 60 && !failed; ++i)
  {
    ControlledStep step;
    step.stress_controlled = {true, true, true, false, false, false};
    step.stress_end = stress;
    step.eroded_fraction_end = 0.001 * i;
    failed = !point.apply(step);
    expect_admissible(law, point.state());
  }
  EXPECT_TRUE(failed);
  EXPECT_GT(point.state().eroded_fraction, 0.02);
  EXPECT_LT(point.state().eroded_fraction, 0.04);
}

TEST(HardCases, ErosionAtFixedStrainRelaxesAPointOnItsAsymptote)
{
  // The last state before a constant-stress erosion failure (η = 0.86) has a plane on its
  // asymptote: under the next step's fe its start stress is outside the admissible set, which
  // a point of an FE mesh meets when its neighbours hold the strain. At zero strain the point
  // must relax (its stress falls), not refuse the step, and the relaxed state must be the one
  // that finer fe steps reach.
  const ChangHicherIntegrator law(seed);
  MaterialPoint point(law, loaded_to(law, 0.86));
  const Vector6 stress = point.state().stress;
  ChangHicherPointState last = point.state();
  for (int i = 1; i <= 60; ++i)
  {
    ControlledStep step;
    step.stress_controlled = {true, true, true, false, false, false};
    step.stress_end = stress;
    step.eroded_fraction_end = 0.0005 * i;
    if (!point.apply(step))
      break;
    last = point.state();
  }
  const double fe_end = last.eroded_fraction + 0.004;
  ChangHicherPointState probe = last;
  probe.void_ratio = (1 + last.void_ratio) * (1 - last.eroded_fraction) / (1 - fe_end) - 1;
  ASSERT_GT(law.max_mobilised_ratio(probe), 1.0);  // the start is inadmissible at the end's e

  // One step, no sub-steps: a sub-step would start where the asymptote has not yet fallen
  // below the plane, which an FE point this close to its asymptote does not find above 1/4096.
  ChangHicherPointState one_step, fine = last, next;
  IntegrationOptions coarse;
  coarse.tolerance = 1e-4;  // the FE scenes' (dike_fill.json): the step's error is 3e-5
  const IntegrationReport report = law.integrate(last, Vector6::Zero(), fe_end, one_step, nullptr, coarse);
  ASSERT_EQ(report.status, IntegrationStatus::ok) << report.error_estimate;
  expect_admissible(law, one_step);
  EXPECT_NEAR(one_step.void_ratio, probe.void_ratio, 1e-12);
  const auto deviator = [](const Vector6 &s) { return s[0] - 0.5 * (s[1] + s[2]); };
  EXPECT_LT(deviator(one_step.stress), deviator(last.stress));
  for (int i = 1; i <= 20; ++i)
  {
    ASSERT_EQ(law.integrate_substepped(fine, Vector6::Zero(), last.eroded_fraction + 0.0002 * i, next, nullptr).status,
              IntegrationStatus::ok);
    fine = next;
  }
  EXPECT_LT((one_step.stress - fine.stress).norm() / fine.stress.norm(), 1e-3);
}

TEST(HardCases, AToePointAtNeutralLoadingSubstepsWithoutCyclingItsLocalNewton)
{
  // A point of the default dike's fill at the toe's tip, p' = 15.6 kPa, mobilised to 0.985 of
  // its asymptote with several planes at neutral loading, and the erosion increment that the FE
  // law (sub-steps to 1/4096) refused there (tests/material/data/dike_toe_point.json). Its local
  // Newton alternates between two sets of loading planes unless the sub-step is tiny. Before the
  // stall rule each refused sub-step ran the cap of 30 iterations twice: 34.9 iterations per
  // accepted sub-step (4,271 sub-steps), 403 for the FE's refusal; now 12.8 (134 sub-steps) and
  // 137. The end stress itself is not checked against a finer reference: at such a point it
  // moves with the partition of the increment by 1e-4 to 2e-2 (measured over partitions into 3,
  // 10 and 30 parts at tolerance 1e-8), the planes near neutral loading switching on one
  // partition and not on another.
  const MaterialCard card = read_card(SUFFUSION_SOURCE_DIR "/material/cards/dike_fill.json");
  const ChangHicherIntegrator law(card.parameters_as<ChangHicherParameters>());
  std::ifstream in(SUFFUSION_SOURCE_DIR "/tests/material/data/dike_toe_point.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json point = nlohmann::json::parse(in);
  ChangHicherPointState start;
  const auto read = [&](const char *key, double *out, std::size_t n) {
    ASSERT_EQ(point[key].size(), n) << key;
    for (std::size_t i = 0; i < n; ++i)
      out[i] = point[key][i].get<double>();
  };
  read("stress", start.stress.data(), 6);
  read("tangent", start.tangent.data(), 36);
  const std::size_t planes = law.n_planes();
  read("sliding", start.sliding.data(), planes);
  ASSERT_EQ(point["plastic_displacement"].size(), planes);
  for (std::size_t k = 0; k < planes; ++k)
    for (int i = 0; i < 3; ++i)
      start.plastic_displacement[k][i] = point["plastic_displacement"][k][i].get<double>();
  start.void_ratio = point["void_ratio"].get<double>();
  start.eroded_fraction = point["eroded_fraction"].get<double>();
  start.specific_volume = point["specific_volume"].get<double>();
  start.error_coefficient = point["error_coefficient"].get<double>();
  Vector6 increment;
  read("strain_increment", increment.data(), 6);
  const double fe_end = point["eroded_fraction_end"].get<double>();
  ASSERT_GT(law.max_mobilised_ratio(start), 0.98);

  ChangHicherPointState end;
  Matrix6 tangent;
  const IntegrationReport report = law.integrate_substepped(start, increment, fe_end, end, &tangent, IntegrationOptions{});
  ASSERT_EQ(report.status, IntegrationStatus::ok);
  expect_admissible(law, end);
  EXPECT_TRUE(tangent.allFinite());
  EXPECT_NEAR(end.eroded_fraction, fe_end, 1e-15);
  EXPECT_GT(report.substeps, 50);  // a hard increment
  EXPECT_LT(static_cast<double>(report.newton_iterations) / report.substeps, 20.0);

  IntegrationOptions finite_element;
  finite_element.max_substeps = 4096;  // ChangHicherLaw's
  const IntegrationReport refused = law.integrate_substepped(start, increment, fe_end, end, &tangent, finite_element);
  EXPECT_EQ(refused.status, IntegrationStatus::failed);
  EXPECT_LT(refused.newton_iterations, 250);
}

TEST(HardCases, UndrainedLoadingIsIsochoric)
{
  const ChangHicherIntegrator law(seed);
  LoadTestOptions options;
  options.axial_strain = 0.05;
  const LoadTestResult result = run_load_test(law, "undrained-triaxial", options);
  ASSERT_FALSE(result.failed);
  for (const LoadRecord &r : result.records)
  {
    EXPECT_NEAR(volumetric_strain(r.strain), 0, 1e-12);
    EXPECT_NEAR(r.void_ratio, seed.e0, 1e-12);
  }
  // The dense sample dilates when drained, so undrained its mean stress rises.
  EXPECT_GT(mean_stress(result.records.back().stress), 100e3);
}

TEST(HardCases, TwoThousandRandomStrainPathsWithoutNaNOrSilentFailure)
{
  const ChangHicherIntegrator law(seed);
  std::mt19937_64 random(20261213);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int refused = 0, opened = 0, accepted = 0;
  for (int path = 0; path < 2000; ++path)
  {
    ChangHicherPointState state = law.initial_state(isotropic(20e3 + 180e3 * uniform(random)), seed.e0), next;
    for (int step = 0; step < 10; ++step)
    {
      // Mostly compressive increments of random direction and size (1e-6 to 1e-3).
      Vector6 increment;
      for (int a = 0; a < 6; ++a)
        increment[a] = normal(random);
      increment.head<3>().array() += 1.0;
      increment *= std::pow(10.0, -6 + 3 * uniform(random)) / increment.norm();
      const double fe = std::min(state.eroded_fraction + 0.002 * uniform(random), 0.1);
      IntegrationOptions options;
      options.max_substeps = 20000;
      const IntegrationReport report = law.integrate_substepped(state, increment, fe, next, nullptr, options);
      if (report.status != IntegrationStatus::ok)
      {
        ASSERT_EQ(report.status, IntegrationStatus::failed);  // said, not silent
        ++refused;
        break;
      }
      ++accepted;
      opened += report.tension_cutoff;
      ASSERT_TRUE(next.stress.allFinite()) << "path " << path << " step " << step;
      ASSERT_TRUE(std::isfinite(next.void_ratio));
      ASSERT_LT(law.max_mobilised_ratio(next), 1.0) << "path " << path << " step " << step;
      state = next;
    }
  }
  EXPECT_GT(accepted, 15000);  // the paths are mostly feasible: the test exercises the integrator
  RecordProperty("refused", refused);
  RecordProperty("opened", opened);
}

TEST(Integration, ManyPointsOnManyThreadsGiveTheSerialResults)
{
  // One const law shared by threads, one state per point: the FE use. Results must not depend on
  // which thread integrates which point.
  const ChangHicherIntegrator law(seed);
  constexpr int points = 64;
  auto run_point = [&](int point) {
    ChangHicherPointState state = law.initial_state(isotropic(50e3 + 2e3 * point), seed.e0), next;
    const Vector6 increment = (Vector6() << 2e-4, -4e-5, -6e-5, 1e-5 * (point % 5), 0, 0).finished();
    for (int step = 0; step < 20; ++step)
    {
      EXPECT_EQ(law.integrate_substepped(state, increment, 0.0005 * step, next, nullptr).status, IntegrationStatus::ok);
      state = next;
    }
    return state.stress;
  };
  std::vector<Vector6> serial(points), threaded(points);
  for (int p = 0; p < points; ++p)
    serial[p] = run_point(p);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int p = t; p < points; p += 4)
        threaded[p] = run_point(p);
    });
  for (std::thread &thread : threads)
    thread.join();
  for (int p = 0; p < points; ++p)
    EXPECT_EQ(serial[p], threaded[p]) << "point " << p;
}

TEST(Integration, TheStoredTangentOnlyPredicts)
{
  // A step starts Newton from σ + D Δε with the tangent D kept in the state. The prediction must
  // change the end state only within the Newton tolerance, whatever it is: the tangent of the
  // last step, none (a virgin state), a stiff one whose prediction is inadmissible (every plane
  // beyond its asymptote) or one that points the wrong way.
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState loaded = loaded_to(law, 0.7);
  ASSERT_FALSE(loaded.tangent.isZero(0));
  // Generic, with every shear: along a zero shear the planes that carry none switch on, the
  // tangent is one-sided there and which side Newton lands on depends on where it started.
  const Vector6 increment = (Vector6() << 1e-5, -3e-6, -4e-6, 1.5e-6, -1e-6, 0.5e-6).finished();
  ChangHicherPointState reference_start = loaded, reference;
  reference_start.tangent.setZero();
  Matrix6 reference_tangent;
  ASSERT_EQ(law.integrate(reference_start, increment, 0.0, reference, &reference_tangent).status, IntegrationStatus::ok);
  // The end state keeps the tangent it returned.
  EXPECT_EQ(reference.tangent, reference_tangent);
  const Matrix6 elastic = law.elastic_tangent(loaded.stress, loaded.void_ratio);
  for (const Matrix6 &predictor : {loaded.tangent, Matrix6(100 * elastic), Matrix6(-elastic)})
  {
    ChangHicherPointState start = loaded, end;
    start.tangent = predictor;
    Matrix6 tangent;
    ASSERT_EQ(law.integrate(start, increment, 0.0, end, &tangent).status, IntegrationStatus::ok);
    EXPECT_LT((end.stress - reference.stress).norm(), 1e-9 * reference.stress.norm());
    EXPECT_LT((tangent - reference_tangent).norm(), 1e-6 * reference_tangent.norm());
    // The history is that of the last iterate when the final correction is below 1e-8 of the
    // stress, so it depends on the path by that much times the sensitivity of the sliding to
    // the stress, a/(a − r) ≈ 10 on the most mobilised planes (measured: 2.1e-8 of the largest
    // sliding). Its effect on the next step's stress is ~1e-8, a hundredth of the tolerance.
    const double largest = *std::max_element(reference.sliding.begin(), reference.sliding.end());
    double worst = 0;
    for (int k = 0; k < law.n_planes(); ++k)
      worst = std::max(worst, std::abs(end.sliding[k] - reference.sliding[k]) / largest);
    EXPECT_LT(worst, 1e-7);
  }
}

TEST(Integration, TheErrorCoefficientPicksTheSubStepsOfALargeIncrement)
{
  // The state carries the last step's error over |Δε|³; an increment whose predicted error
  // exceeds the tolerance starts sub-stepping without a whole step that would be rejected. The
  // end is the same within the tolerance; a wrong coefficient costs sub-steps, not accuracy.
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState loaded = loaded_to(law, 0.7);
  ASSERT_GT(loaded.error_coefficient, 0);
  const Vector6 increment = (Vector6() << 1e-4, -2e-5, -3e-5, 1e-5, 0, 0).finished();
  ChangHicherPointState unknown = loaded, wrong = loaded;
  unknown.error_coefficient = 0;
  wrong.error_coefficient = 1e30;
  ChangHicherPointState predicted_end, unknown_end, wrong_end;
  const IntegrationReport predicted = law.integrate_substepped(loaded, increment, 0.0, predicted_end, nullptr);
  const IntegrationReport without = law.integrate_substepped(unknown, increment, 0.0, unknown_end, nullptr);
  const IntegrationReport overcautious = law.integrate_substepped(wrong, increment, 0.0, wrong_end, nullptr);
  ASSERT_EQ(predicted.status, IntegrationStatus::ok);
  ASSERT_EQ(without.status, IntegrationStatus::ok);
  ASSERT_EQ(overcautious.status, IntegrationStatus::ok);
  EXPECT_GT(without.substeps, 1);
  EXPECT_LT(predicted.newton_iterations, without.newton_iterations);
  EXPECT_LE(overcautious.substeps, 20);  // the first sub-step is never below a tenth
  const double tolerance = seed.tolerance;
  EXPECT_LT((predicted_end.stress - unknown_end.stress).norm(), 2 * tolerance * unknown_end.stress.norm());
  EXPECT_LT((wrong_end.stress - unknown_end.stress).norm(), 2 * tolerance * unknown_end.stress.norm());
  // The end state carries its own coefficient on.
  EXPECT_GT(predicted_end.error_coefficient, 0);
}
