// The Mohr–Coulomb law: each return of the exact principal-stress mapping (main plane, right and
// left edge, apex, tension cut-off) lands on the surface in its region, and its consistent tangent
// matches central differences of the mapping; elastic inside; strength reduction; bad input.

#include "suffusion/material/linear_elastic.hpp"
#include "suffusion/material/mohr_coulomb.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace suffusion::material;

namespace
{
const double degree = std::acos(-1.0) / 180.0;

MohrCoulombParameters griffiths_lane(double psi_deg, double tension_cutoff = HUGE_VAL)
{
  MohrCoulombParameters p;
  p.young = 1e8;
  p.poisson = 0.3;
  p.cohesion = 10e3;
  p.phi_deg = 20;
  p.psi_deg = psi_deg;
  p.tension_cutoff = tension_cutoff;
  return p;
}

/// A stress (compression positive) with the given principal values on axes turned away from the
/// coordinate axes, so that the spin terms of the tangent take part.
Vector6 turned_stress(double first, double second, double third)
{
  const Matrix3 axes = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  return stress_voigt(axes * Vector3(first, second, third).asDiagonal() * axes.transpose());
}

/// The start state and strain increment whose elastic trial is `trial`, from an admissible start.
struct Step
{
  MohrCoulombState start;
  Vector6 increment;
};
Step step_to(const MohrCoulombLaw &law, const Vector6 &trial)
{
  const Vector6 start = turned_stress(40e3, 30e3, 35e3);
  const Matrix6 compliance = law.elastic_tangent(MohrCoulombState()).inverse();
  return {MohrCoulombState(start), compliance * (trial - start)};
}

MohrCoulombState integrated(const MohrCoulombLaw &law, const Step &step, Matrix6 *tangent = nullptr)
{
  MohrCoulombState end;
  EXPECT_EQ(law.integrate_point(step.start, step.increment, end, tangent).status, IntegrationStatus::ok);
  return end;
}

/// Central differences of the return mapping's end stress with respect to the strain increment.
Matrix6 numerical_tangent(const MohrCoulombLaw &law, const Step &step)
{
  const double h = 1e-9;  // strains here are ~1e-3; round-off and curvature both stay below 1e-7
  Matrix6 numerical;
  for (int j = 0; j < 6; ++j)
  {
    Step plus = step, minus = step;
    plus.increment[j] += h;
    minus.increment[j] -= h;
    numerical.col(j) = (integrated(law, plus).stress() - integrated(law, minus).stress()) / (2 * h);
  }
  return numerical;
}

/// Principal stresses, tension positive and descending (the book's σ1 ≥ σ2 ≥ σ3).
Vector3 tensile_principal(const Vector6 &stress)
{
  return -Eigen::SelfAdjointEigenSolver<Matrix3>(stress_tensor(stress)).eigenvalues();
}

struct RegionCase
{
  const char *name;
  Vector3 trial;  ///< principal trial stresses, compression positive
  MohrCoulombReturn expected;
};
// c = 10 kPa, φ = 20°: the apex is at 27.5 kPa of isotropic tension.
const RegionCase region_cases[] = {
    {"main plane", {300e3, 160e3, 50e3}, MohrCoulombReturn::main_plane},
    {"right edge", {300e3, 290e3, 50e3}, MohrCoulombReturn::right_edge},
    {"left edge", {300e3, 60e3, 50e3}, MohrCoulombReturn::left_edge},
    {"apex", {-50e3, -40e3, -45e3}, MohrCoulombReturn::apex},
};

/// ‖tangent − reference‖ / ‖elastic‖: the scale of a material stiffness.
double relative_to_elastic(const MohrCoulombLaw &law, const Matrix6 &tangent, const Matrix6 &reference)
{
  return (tangent - reference).norm() / law.elastic_tangent(MohrCoulombState()).norm();
}
}  // namespace

class MohrCoulombRegions : public ::testing::TestWithParam<double>
{
};

TEST_P(MohrCoulombRegions, ReturnLiesOnTheSurfaceInItsRegionWithTheConsistentTangent)
{
  const MohrCoulombLaw law(griffiths_lane(GetParam()));
  const Matrix6 elastic = law.elastic_tangent(MohrCoulombState());
  for (const RegionCase &region : region_cases)
  {
    SCOPED_TRACE(region.name);
    const Step step = step_to(law, turned_stress(region.trial[0], region.trial[1], region.trial[2]));
    Matrix6 tangent;
    const MohrCoulombState end = integrated(law, step, &tangent);
    EXPECT_EQ(end.last_return(), region.expected);
    const double scale = end.stress().cwiseAbs().maxCoeff() + law.parameters().cohesion;
    EXPECT_LE(std::abs(law.yield_function(end.stress())), 1e-9 * scale);
    EXPECT_GT(end.plastic_measure(), 0.0);

    const Vector3 principal = tensile_principal(end.stress());
    if (region.expected == MohrCoulombReturn::right_edge)
    {
      EXPECT_NEAR(principal[1], principal[2], 1e-9 * scale);
    }
    if (region.expected == MohrCoulombReturn::left_edge)
    {
      EXPECT_NEAR(principal[0], principal[1], 1e-9 * scale);
    }
    if (region.expected == MohrCoulombReturn::apex)
    {
      const double apex = 10e3 / std::tan(20 * degree);
      EXPECT_LE((end.stress() - (Vector6() << -apex, -apex, -apex, 0, 0, 0).finished()).norm(), 1e-9 * apex);
    }

    // At the apex the exact tangent is zero; the law adds a small fraction of the elastic one.
    const double added = region.expected == MohrCoulombReturn::apex ? MohrCoulombLaw::vertex_stiffness_fraction : 0.0;
    EXPECT_LE(relative_to_elastic(law, tangent - added * elastic, numerical_tangent(law, step)), 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Dilatancy, MohrCoulombRegions, ::testing::Values(0.0, 10.0, 20.0),
                         [](const auto &info) { return "psi" + std::to_string(int(info.param)); });

TEST(MohrCoulomb, MainPlaneTangentIsNotSymmetricWhenNonAssociated)
{
  for (double psi : {10.0, 20.0})
  {
    const MohrCoulombLaw law(griffiths_lane(psi));
    Matrix6 tangent;
    integrated(law, step_to(law, turned_stress(300e3, 160e3, 50e3)), &tangent);
    const double asymmetry = (tangent - tangent.transpose()).norm() / tangent.norm();
    if (psi < 20.0)
      EXPECT_GT(asymmetry, 1e-3);
    else
      EXPECT_LT(asymmetry, 1e-12);
  }
}

TEST(MohrCoulomb, EdgeOfExactlyRepeatedEigenvaluesHasTheLimitTangent)
{
  // A triaxial compression trial on the coordinate axes: two trial eigenvalues coincide exactly,
  // the spin term of that pair takes its limit.
  const MohrCoulombLaw law(griffiths_lane(10.0));
  const Step step = step_to(law, (Vector6() << 300e3, 300e3, 50e3, 0, 0, 0).finished());
  Matrix6 tangent;
  EXPECT_EQ(integrated(law, step, &tangent).last_return(), MohrCoulombReturn::right_edge);
  EXPECT_LE(relative_to_elastic(law, tangent, numerical_tangent(law, step)), 1e-6);
}

TEST(MohrCoulomb, InsideTheSurfaceIsElastic)
{
  const MohrCoulombLaw law(griffiths_lane(0.0));
  const Step step = step_to(law, turned_stress(100e3, 60e3, 50e3));
  Matrix6 tangent;
  const MohrCoulombState end = integrated(law, step, &tangent);
  EXPECT_EQ(end.last_return(), MohrCoulombReturn::elastic);
  EXPECT_LT(law.yield_function(end.stress()), 0.0);
  EXPECT_EQ(end.stress(), step.start.stress() + law.elastic_tangent(end) * step.increment);
  EXPECT_EQ(tangent, law.elastic_tangent(end));
  EXPECT_EQ(end.plastic_measure(), 0.0);
}

TEST(MohrCoulomb, PlasticMeasureIsTheEquivalentPlasticStrain)
{
  const MohrCoulombLaw law(griffiths_lane(10.0));
  const Step step = step_to(law, turned_stress(300e3, 160e3, 50e3));
  const MohrCoulombState end = integrated(law, step);
  const Matrix6 compliance = law.elastic_tangent(end).inverse();
  const Matrix3 plastic = strain_tensor(step.increment - compliance * (end.stress() - step.start.stress()));
  EXPECT_NEAR(end.plastic_measure(), std::sqrt(2.0 / 3.0) * plastic.norm(), 1e-12 * plastic.norm());
  // Accumulated: a zero increment from the returned state (on the surface) adds nothing.
  MohrCoulombState again;
  law.integrate_point(end, Vector6::Zero(), again, nullptr);
  EXPECT_NEAR(again.plastic_measure(), end.plastic_measure(), 1e-12 * end.plastic_measure());
}

TEST(MohrCoulomb, CohesionlessApexIsZeroStressWithASmallStiffness)
{
  MohrCoulombParameters p = griffiths_lane(30.0);
  p.cohesion = 0;
  p.phi_deg = 30;
  const MohrCoulombLaw law(p);
  const Step step = step_to(law, turned_stress(-5e3, -2e3, -3e3));
  Matrix6 tangent;
  MohrCoulombState end;
  const IntegrationReport report = law.integrate_point(step.start, step.increment, end, &tangent);
  EXPECT_TRUE(report.tension_cutoff);
  EXPECT_EQ(end.last_return(), MohrCoulombReturn::apex);
  EXPECT_EQ(end.stress(), Vector6::Zero());
  EXPECT_EQ(tangent, MohrCoulombLaw::vertex_stiffness_fraction * law.elastic_tangent(end));
  EXPECT_LE(numerical_tangent(law, step).norm(), 1e-9 * tangent.norm());
}

TEST(MohrCoulomb, TensionCutoffLimitsTheMostTensileStress)
{
  const double cutoff = 5e3;
  const MohrCoulombLaw law(griffiths_lane(10.0, cutoff));
  const Matrix6 elastic = law.elastic_tangent(MohrCoulombState());
  const struct
  {
    const char *name;
    Vector3 trial;
    bool vertex;  ///< three planes fix the stress
  } cases[] = {
      {"cut-off alone", {-8e3, 0, 5e3}, false},
      {"cut-off with the main plane", {-40e3, 0, 30e3}, false},
      {"cut-off with the right edge: a vertex", {-100e3, 0, 30e3}, true},
      {"isotropic tension: the cut-off's apex", {-20e3, -18e3, -19e3}, true},
  };
  for (const auto &c : cases)
  {
    SCOPED_TRACE(c.name);
    const Step step = step_to(law, turned_stress(c.trial[0], c.trial[1], c.trial[2]));
    Matrix6 tangent;
    MohrCoulombState end;
    const IntegrationReport report = law.integrate_point(step.start, step.increment, end, &tangent);
    ASSERT_EQ(report.status, IntegrationStatus::ok);
    EXPECT_TRUE(report.tension_cutoff);
    EXPECT_EQ(end.last_return(), MohrCoulombReturn::tension_cutoff);
    const Vector3 principal = tensile_principal(end.stress());
    EXPECT_NEAR(principal[0], cutoff, 1e-9 * 100e3);
    EXPECT_LE(law.yield_function(end.stress()), 1e-9 * 100e3);
    if (c.vertex)
    {
      EXPECT_NEAR(principal[1], principal[2], 1e-9 * 100e3);
    }
    const double added = c.vertex ? MohrCoulombLaw::vertex_stiffness_fraction : 0.0;
    EXPECT_LE(relative_to_elastic(law, tangent - added * elastic, numerical_tangent(law, step)), 1e-6);
  }
}

TEST(MohrCoulomb, CutoffAtOrAboveTheApexNeverBinds)
{
  const MohrCoulombLaw with(griffiths_lane(10.0, 30e3)), without(griffiths_lane(10.0));
  const Step step = step_to(with, turned_stress(-50e3, -40e3, -45e3));
  EXPECT_EQ(integrated(with, step).stress(), integrated(without, step).stress());
  EXPECT_EQ(integrated(with, step).last_return(), MohrCoulombReturn::apex);
}

TEST(MohrCoulomb, RandomTrialsEndAdmissible)
{
  std::mt19937 random(6);
  std::uniform_real_distribution<double> stress(-60e3, 300e3);
  for (double cutoff : {HUGE_VAL, 5e3, 0.0})
    for (double psi : {0.0, 20.0})
    {
      const MohrCoulombLaw law(griffiths_lane(psi, cutoff));
      for (int i = 0; i < 500; ++i)
      {
        Vector6 trial;
        for (int k = 0; k < 6; ++k)
          trial[k] = k < 3 ? stress(random) : 0.3 * stress(random);
        const Step step = step_to(law, trial);
        const MohrCoulombState end = integrated(law, step);
        const double scale = 1e-9 * (trial.cwiseAbs().maxCoeff() + 10e3);
        EXPECT_LE(law.yield_function(end.stress()), scale) << "trial " << trial.transpose();
        EXPECT_LE(tensile_principal(end.stress())[0], std::min(cutoff, 10e3 / std::tan(20 * degree)) + scale);
      }
    }
}

TEST(MohrCoulomb, StrengthReductionDividesCohesionAndTangents)
{
  const MohrCoulombLaw law(griffiths_lane(20.0, 2e3));
  const auto reduced = law.with_strength_reduced(1.5);
  const auto &p = dynamic_cast<const MohrCoulombLaw &>(*reduced).parameters();
  EXPECT_DOUBLE_EQ(p.cohesion, 10e3 / 1.5);
  EXPECT_NEAR(std::tan(p.phi_deg * degree), std::tan(20 * degree) / 1.5, 1e-14);
  EXPECT_DOUBLE_EQ(p.psi_deg, p.phi_deg);  // ψ = φ stays associated
  EXPECT_EQ(p.tension_cutoff, 2e3);
  EXPECT_EQ(p.young, 1e8);

  const auto non_associated = MohrCoulombLaw(griffiths_lane(10.0)).with_strength_reduced(2.0);
  const auto &q = dynamic_cast<const MohrCoulombLaw &>(*non_associated).parameters();
  EXPECT_NEAR(std::tan(q.psi_deg * degree), std::tan(10 * degree) / 2.0, 1e-14);
  EXPECT_LT(q.psi_deg, q.phi_deg);
  EXPECT_THROW(law.with_strength_reduced(0.0), std::invalid_argument);
}

TEST(MohrCoulomb, NonFiniteInputFailsAndLeavesTheEndUntouched)
{
  const MohrCoulombLaw law(griffiths_lane(0.0));
  const MohrCoulombState start(turned_stress(40e3, 30e3, 35e3));
  MohrCoulombState end(turned_stress(1, 2, 3));
  const Vector6 untouched = end.stress();
  Vector6 increment = Vector6::Zero();
  increment[4] = std::nan("");
  EXPECT_EQ(law.integrate_point(start, increment, end, nullptr).status, IntegrationStatus::failed);
  increment[4] = HUGE_VAL;
  EXPECT_EQ(law.integrate_point(start, increment, end, nullptr).status, IntegrationStatus::failed);
  EXPECT_EQ(end.stress(), untouched);
}

TEST(MohrCoulomb, ConstructorRejectsParametersOutsideTheCardRanges)
{
  MohrCoulombParameters p = griffiths_lane(25.0);  // ψ > φ
  EXPECT_THROW(MohrCoulombLaw{p}, std::invalid_argument);
  p = griffiths_lane(0.0, -1.0);
  EXPECT_THROW(MohrCoulombLaw{p}, std::invalid_argument);
}
