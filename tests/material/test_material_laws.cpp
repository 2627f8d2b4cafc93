// The law-agnostic interface (law.hpp): make_law for every shipped card, the batch report's
// folding, the linear-elastic law, and the Chang–Hicher adapter, which must give exactly what
// ChangHicherIntegrator::integrate_substepped gives.

#include "law_fixtures.hpp"

#include "suffusion/material/chang_hicher_law.hpp"
#include "suffusion/material/law.hpp"
#include "suffusion/material/linear_elastic.hpp"
#include "suffusion/material/mohr_coulomb.hpp"
#include "suffusion/material/plane_rule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace suffusion::material;
using suffusion::material::testing::isotropic;

namespace
{
const double degree = std::acos(-1.0) / 180.0;

std::unique_ptr<MaterialLaw> card_law(const std::string &name)
{
  return make_law(read_card(SUFFUSION_SOURCE_DIR "/material/cards/" + name));
}

IntegrationReport report_of(IntegrationStatus status, double factor = 1.0, int iterations = 0,
                            bool tension_cutoff = false)
{
  IntegrationReport report;
  report.status = status;
  report.suggested_step_factor = factor;
  report.newton_iterations = iterations;
  report.tension_cutoff = tension_cutoff;
  return report;
}

/// One point through the interface: start → end with the increment; returns the batch report.
BatchReport integrate_one(const MaterialLaw &law, const MaterialState &start, const Vector6 &increment,
                          double eroded_fraction, MaterialState &end, Matrix6 *tangent)
{
  const MaterialState *starts[] = {&start};
  MaterialState *ends[] = {&end};
  PointBatch batch;
  batch.size = 1;
  batch.start = starts;
  batch.strain_increment = &increment;
  batch.eroded_fraction_end = &eroded_fraction;
  batch.end = ends;
  batch.tangent = tangent;
  return law.integrate(batch);
}
}  // namespace

TEST(MaterialLaws, MakeLawBuildsEveryShippedCard)
{
  const struct
  {
    const char *card, *model;
  } cards[] = {{"seed_table2.json", "chang-hicher"},
               {"dem_calibrated.json", "chang-hicher"},
               {"griffiths_lane_ex1.json", "mohr-coulomb"},
               {"ssnp006.json", "mohr-coulomb"},
               {"infinite_slope.json", "mohr-coulomb"},
               {"dike_fill_mohr_coulomb.json", "mohr-coulomb"},
               {"elastic_column.json", "linear-elastic"}};
  for (const auto &c : cards)
  {
    SCOPED_TRACE(c.card);
    const auto law = card_law(c.card);
    EXPECT_EQ(law->model(), c.model);
    const auto state = law->create_state(isotropic(50e3));
    EXPECT_EQ(state->stress(), isotropic(50e3));
    EXPECT_EQ(law->with_strength_reduced(1.3)->model(), c.model);
  }
  const auto slope_law = card_law("infinite_slope.json"), griffiths_law = card_law("griffiths_lane_ex1.json");
  const auto &slope = dynamic_cast<const MohrCoulombLaw &>(*slope_law).parameters();
  EXPECT_EQ(slope.cohesion, 0.0);
  EXPECT_EQ(slope.tension_cutoff, HUGE_VAL);
  const auto &griffiths = dynamic_cast<const MohrCoulombLaw &>(*griffiths_law).parameters();
  EXPECT_EQ(griffiths.young, 1e8);
  EXPECT_EQ(griffiths.cohesion, 10e3);
  EXPECT_EQ(griffiths.psi_deg, 0.0);
}

TEST(MaterialLaws, FoldReportKeepsTheWorstStatusAndItsFirstPoint)
{
  BatchReport batch;
  const IntegrationReport reports[] = {
      report_of(IntegrationStatus::ok, 1.0, 2, true),
      report_of(IntegrationStatus::needs_smaller_step, 0.5, 3),
      report_of(IntegrationStatus::failed, 1.0, 4),
      report_of(IntegrationStatus::needs_smaller_step, 0.3, 1),
      report_of(IntegrationStatus::failed, 1.0, 0),
      report_of(IntegrationStatus::ok, 1.0, 1, true),
  };
  for (int point = 0; point < 6; ++point)
  {
    fold_report(batch, point, reports[point]);
    if (point == 0)
    {
      EXPECT_EQ(batch.status, IntegrationStatus::ok);
      EXPECT_EQ(batch.decisive_point, -1);
    }
    if (point == 1)
    {
      EXPECT_EQ(batch.status, IntegrationStatus::needs_smaller_step);
      EXPECT_EQ(batch.decisive_point, 1);
    }
  }
  EXPECT_EQ(batch.status, IntegrationStatus::failed);
  EXPECT_EQ(batch.decisive_point, 2);
  EXPECT_EQ(batch.suggested_step_factor, 0.3);
  EXPECT_EQ(batch.newton_iterations, 11);
  EXPECT_EQ(batch.tension_cutoff_points, 2);
}

TEST(MaterialLaws, BatchWritesTheGoodPointsAndNamesTheBadOne)
{
  const auto law = card_law("griffiths_lane_ex1.json");
  std::vector<std::unique_ptr<MaterialState>> starts, ends;
  for (int i = 0; i < 3; ++i)
  {
    starts.push_back(law->create_state(isotropic(100e3)));
    ends.push_back(law->create_state(Vector6::Zero()));
  }
  const MaterialState *start[] = {starts[0].get(), starts[1].get(), starts[2].get()};
  MaterialState *end[] = {ends[0].get(), ends[1].get(), ends[2].get()};
  Vector6 increments[3] = {Vector6::Zero(), Vector6::Zero(), Vector6::Zero()};
  increments[0][0] = 1e-4;
  increments[1][0] = std::nan("");
  increments[2][3] = 1e-2;  // far beyond the surface: a plastic return
  Matrix6 tangents[3];
  PointBatch batch{3, start, increments, nullptr, end, tangents};  // no fe: the law has none
  const BatchReport report = law->integrate(batch);
  EXPECT_EQ(report.status, IntegrationStatus::failed);
  EXPECT_EQ(report.decisive_point, 1);
  EXPECT_EQ(ends[0]->stress(), isotropic(100e3) + law->elastic_tangent(*ends[0]) * increments[0]);
  EXPECT_EQ(ends[1]->stress(), Vector6::Zero());  // untouched
  EXPECT_GT(ends[2]->plastic_measure(), 0.0);
  EXPECT_NE(tangents[2], law->elastic_tangent(*ends[2]));
}

TEST(MaterialLaws, StatesCopyThroughTheInterface)
{
  for (const char *card : {"seed_table2.json", "ssnp006.json", "elastic_column.json"})
  {
    SCOPED_TRACE(card);
    const auto law = card_law(card);
    const auto start = law->create_state(isotropic(100e3));
    auto end = law->create_state(Vector6::Zero());
    const Vector6 increment = (Vector6() << 2e-3, -5e-4, -5e-4, 1e-4, 0, 0).finished();
    ASSERT_EQ(integrate_one(*law, *start, increment, 0.0, *end, nullptr).status, IntegrationStatus::ok);
    const auto copy = end->clone();
    EXPECT_EQ(copy->stress(), end->stress());
    EXPECT_EQ(copy->plastic_measure(), end->plastic_measure());
    EXPECT_EQ(copy->void_ratio(), end->void_ratio());
    auto assigned = law->create_state(Vector6::Zero());
    assigned->assign(*end);
    EXPECT_EQ(assigned->stress(), end->stress());
    EXPECT_EQ(assigned->plastic_measure(), end->plastic_measure());
  }
}

TEST(MaterialLaws, LinearElasticIsHookesLaw)
{
  const auto law = card_law("elastic_column.json");
  const double young = 1e7, poisson = 0.3;
  const auto start = law->create_state(isotropic(10e3));
  auto end = law->create_state(Vector6::Zero());
  // Uniaxial stress: ε = (1, −ν, −ν) σ/E plus a shear γ = τ/G.
  const double sigma = 2e3, tau = 1e3;
  const Vector6 increment =
      (Vector6() << sigma / young, -poisson * sigma / young, -poisson * sigma / young,
       tau * 2 * (1 + poisson) / young, 0, 0).finished();
  Matrix6 tangent;
  ASSERT_EQ(integrate_one(*law, *start, increment, 0.0, *end, &tangent).status, IntegrationStatus::ok);
  const Vector6 expected = isotropic(10e3) + (Vector6() << sigma, 0, 0, tau, 0, 0).finished();
  EXPECT_LE((end->stress() - expected).norm(), 1e-9 * sigma);
  EXPECT_EQ(tangent, law->elastic_tangent(*end));
  EXPECT_EQ(tangent, isotropic_elastic_tangent(young, poisson));
  EXPECT_EQ(end->plastic_measure(), 0.0);
  EXPECT_EQ(end->void_ratio(), 0.0);
  // Strength reduction leaves an elastic law as it was.
  const auto reduced = law->with_strength_reduced(2.0);
  auto reduced_end = reduced->create_state(Vector6::Zero());
  integrate_one(*reduced, *start, increment, 0.0, *reduced_end, nullptr);
  EXPECT_EQ(reduced_end->stress(), end->stress());
}

TEST(MaterialLaws, ChangHicherThroughTheInterfaceEqualsTheLawItself)
{
  const MaterialCard card = read_card(SUFFUSION_SOURCE_DIR "/material/cards/seed_table2.json");
  const auto &parameters = card.parameters_as<ChangHicherParameters>();
  const auto material = make_law(card);
  const ChangHicherIntegrator law(parameters);

  auto state = material->create_state(isotropic(100e3));
  auto next = material->create_state(Vector6::Zero());
  ChangHicherPointState direct = law.initial_state(isotropic(100e3), parameters.e0), direct_next;
  EXPECT_EQ(state->void_ratio(), parameters.e0);

  // A drained-triaxial-like path into the plastic range, with erosion in the last steps.
  const Vector6 increment = (Vector6() << 5e-4, -1e-4, -1e-4, 0, 0, 0).finished();
  for (int step = 0; step < 12; ++step)
  {
    const double fe = step < 8 ? 0.0 : 0.002 * (step - 7);
    Matrix6 tangent, direct_tangent;
    const BatchReport report = integrate_one(*material, *state, increment, fe, *next, &tangent);
    const IntegrationReport expected = law.integrate_substepped(direct, increment, fe, direct_next, &direct_tangent);
    ASSERT_EQ(report.status, expected.status);
    ASSERT_EQ(expected.status, IntegrationStatus::ok);
    EXPECT_EQ(report.newton_iterations, expected.newton_iterations);
    EXPECT_EQ(next->stress(), direct_next.stress);
    EXPECT_EQ(tangent, direct_tangent);
    EXPECT_EQ(next->void_ratio(), direct_next.void_ratio);
    state->assign(*next);
    direct = direct_next;
  }
  const auto &wrapped = dynamic_cast<const ChangHicherState &>(*state).point();
  EXPECT_EQ(wrapped.sliding, direct.sliding);
  EXPECT_EQ(wrapped.eroded_fraction, direct.eroded_fraction);
  EXPECT_EQ(material->elastic_tangent(*state), law.elastic_tangent(direct.stress, direct.void_ratio));

  // A batch without eroded fractions keeps each point's (here 0.008).
  const MaterialState *starts[] = {state.get()};
  MaterialState *ends[] = {next.get()};
  PointBatch batch{1, starts, &increment, nullptr, ends, nullptr};
  ASSERT_EQ(material->integrate(batch).status, IntegrationStatus::ok);
  ASSERT_EQ(law.integrate_substepped(direct, increment, direct.eroded_fraction, direct_next, nullptr).status,
            IntegrationStatus::ok);
  EXPECT_EQ(direct.eroded_fraction, 0.008);
  EXPECT_EQ(next->stress(), direct_next.stress);

  // The plastic measure: (2/l) Σ w Δ^p, grown from zero at the isotropic start.
  PlaneRule rule;
  ASSERT_TRUE(make_plane_rule(parameters.planes, rule));
  double measure = 0;
  for (int plane = 0; plane < law.n_planes(); ++plane)
    measure += 2.0 * rule.weights[plane] * direct.sliding[plane] / parameters.branch_length;
  EXPECT_GT(measure, 1e-3);
  EXPECT_NEAR(state->plastic_measure(), measure, 1e-12 * measure);
  // At an isotropic stress no plane slides (round-off sliding is below 1e-19 of l).
  EXPECT_LT(material->create_state(isotropic(100e3))->plastic_measure(), 1e-15);
}

TEST(MaterialLaws, ChangHicherStrengthReductionDividesBothTangents)
{
  const auto law = card_law("seed_table2.json");
  const auto reduced = law->with_strength_reduced(1.4);
  const auto &p = dynamic_cast<const ChangHicherLaw &>(*reduced).integrator().parameters();
  EXPECT_NEAR(std::tan(p.phi_mu_deg * degree), std::tan(19 * degree) / 1.4, 1e-14);
  EXPECT_NEAR(std::tan(p.phi_0_deg * degree), std::tan(19 * degree) / 1.4, 1e-14);
  EXPECT_EQ(p.e0, 0.631);
  EXPECT_EQ(p.m, 3.0);
  EXPECT_THROW(law->with_strength_reduced(-1.0), std::invalid_argument);
}

TEST(MaterialLaws, ChangHicherReportsTheOpeningPoint)
{
  const auto law = card_law("seed_table2.json");
  const auto start = law->create_state(isotropic(1e3));
  auto end = law->create_state(Vector6::Zero());
  const Vector6 extension = (Vector6() << -1e-2, -1e-2, -1e-2, 0, 0, 0).finished();
  const BatchReport report = integrate_one(*law, *start, extension, 0.0, *end, nullptr);
  EXPECT_EQ(report.status, IntegrationStatus::ok);
  EXPECT_EQ(report.tension_cutoff_points, 1);
  EXPECT_EQ(end->stress(), Vector6::Zero());
}
