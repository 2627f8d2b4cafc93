// The law's micromechanics: static hypothesis, elasticity, the consistent tangent, objectivity.

#include "suffusion/material/card.hpp"
#include "suffusion/material/chang_hicher_integrator.hpp"

#include "law_fixtures.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

using namespace suffusion::material;
using namespace suffusion::material::testing;

namespace
{
const ChangHicherParameters seed{};  // the defaults are the seed's Table 2
}  // namespace

TEST(ChangHicher, IsotropicBulkModulusIsNlSquaredKnOverNine)
{
  const ChangHicherIntegrator law(seed);
  const Matrix6 tangent = law.elastic_tangent(Vector6::Zero(), seed.e0);
  // K = (N/V) l² k_n / 9 with N/V = ρ / l³ at e0 and k_n = (k_n/D) l.
  const double l = seed.branch_length;
  const double expected = seed.contact_density / (l * l * l) * l * l * seed.kn_over_d * l / 9.0;
  const double bulk = tangent.topLeftCorner<3, 3>().sum() / 9.0;
  EXPECT_NEAR(bulk, expected, 1e-9 * expected);
  // The same from an actual isotropic increment of the integrator (no sliding at r = 0).
  ChangHicherPointState start = law.initial_state(isotropic(100e3), seed.e0), end;
  // A volumetric strain at constant e would need e to stay put: use a tiny one and compare.
  const double strain = 1e-7;
  ASSERT_EQ(law.integrate(start, (Vector6() << strain, strain, strain, 0, 0, 0).finished(), 0.0, end, nullptr).status,
            IntegrationStatus::ok);
  const double measured = (mean_stress(end.stress) - 100e3) / (3 * strain);
  // The void ratio falls with the strain, so N/V rises (Eq. 14) and the pre-stress adds
  // p (1+e) d ln c/de = p (1 + 2e)/e to the tangent bulk modulus.
  const double with_contact_growth = expected + 100e3 * (1 + 2 * seed.e0) / seed.e0;
  EXPECT_NEAR(measured, with_contact_growth, 1e-5 * expected);
  EXPECT_GT(std::abs(measured - expected), 1e-3 * expected);  // the growth term is really there
}

TEST(ChangHicher, StaticHypothesisReproducesTheStress)
{
  // σ = (N l / V) Σ w f ⊗ n with f = σ A⁻¹ n / ((N/V) l): exact for any stress and rule.
  for (const std::string rule_name : {"bazant-oh-21", "bazant-oh-33", "bazant-oh-37"})
  {
    PlaneRule rule;
    ASSERT_TRUE(make_plane_rule(rule_name, rule));
    Matrix3 fabric = Matrix3::Zero();
    for (std::size_t a = 0; a < rule.normals.size(); ++a)
      fabric += rule.weights[a] * rule.normals[a] * rule.normals[a].transpose();
    Matrix3 stress;
    stress << 120e3, 15e3, -7e3, 15e3, 80e3, 22e3, -7e3, 22e3, 95e3;
    const double nl_over_v = 3.14e9 * 1e-3;
    Matrix3 rebuilt = Matrix3::Zero();
    for (std::size_t a = 0; a < rule.normals.size(); ++a)
    {
      const Vector3 force = stress * fabric.inverse() * rule.normals[a] / nl_over_v;
      rebuilt += nl_over_v * rule.weights[a] * force * rule.normals[a].transpose();
    }
    EXPECT_LT((rebuilt - stress).norm(), 1e-9 * stress.norm()) << rule_name;
  }
}

TEST(ChangHicher, ConsistentTangentMatchesFiniteDifferencesInThePlasticRegime)
{
  for (const std::string rule : {"bazant-oh-21", "bazant-oh-37"})
  {
    ChangHicherParameters p = seed;
    p.planes = rule;
    const ChangHicherIntegrator law(p);
    const ChangHicherPointState start = sheared_state(law, 0.004, 40);
    ASSERT_GT(law.max_mobilised_ratio(start), 0.5);
    // A loading increment with shear and volume change, so that every term of the tangent acts.
    const Vector6 increment = (Vector6() << 2e-5, -6e-6, -8e-6, 3e-6, -2e-6, 1e-6).finished();
    ChangHicherPointState end;
    Matrix6 tangent;
    IntegrationOptions options;
    options.tolerance = 1e-2;  // one step, no sub-steps: the tangent is then exactly consistent
    const IntegrationReport report = law.integrate(start, increment, 0.0, end, &tangent, options);
    ASSERT_EQ(report.status, IntegrationStatus::ok);
    const Matrix6 numerical = numerical_tangent(law, start, increment, 0.0, options);
    const double error = (tangent - numerical).norm() / numerical.norm();
    EXPECT_LT(error, 1e-5) << rule << "\nanalytical\n" << tangent << "\nnumerical\n" << numerical;
  }
}

TEST(ChangHicher, ConsistentTangentIncludesErosion)
{
  // The tangent at a step that also raises fe: e then depends on both, and the test checks that
  // the void-ratio coupling of the tangent is right when N/V and tan Φ_p move with erosion.
  const ChangHicherIntegrator law(seed);
  const ChangHicherPointState start = sheared_state(law, 0.003, 30);
  // Generic, not axisymmetric: at σ2 = σ3 the lateral planes carry no shear, and their
  // contraction ∝ |T| has a kink there where no derivative exists.
  const Vector6 increment = (Vector6() << 1e-5, -2e-6, -3e-6, 2e-6, -1e-6, 1e-6).finished();
  IntegrationOptions options;
  options.tolerance = 1e-2;
  ChangHicherPointState end;
  Matrix6 tangent;
  ASSERT_EQ(law.integrate(start, increment, 0.002, end, &tangent, options).status, IntegrationStatus::ok);
  const Matrix6 numerical = numerical_tangent(law, start, increment, 0.002, options);
  EXPECT_LT((tangent - numerical).norm() / numerical.norm(), 1e-5);
}

TEST(ChangHicher, ConsistentTangentAlongTheTriaxialAndWithErosion)
{
  // Wider than the two tests above: states from early hardening to past the peak, small and
  // large steps, with and without erosion in the step (in three of these cases the tangent and
  // central differences once differed by up to 1e-4).
  const ChangHicherIntegrator law(seed);
  IntegrationOptions options;
  options.tolerance = 1e-2;  // one step: the tangent is then exactly consistent
  for (const double axial : {0.004, 0.02, 0.04})
  {
    const ChangHicherPointState start = sheared_state(law, axial, 40);
    for (const double scale : {1.0, 10.0})
      for (const double fe : {0.0, 0.002})
      {
        const Vector6 increment = scale * (Vector6() << 2e-5, -6e-6, -8e-6, 3e-6, -2e-6, 1e-6).finished();
        ChangHicherPointState end;
        Matrix6 tangent;
        ASSERT_EQ(law.integrate(start, increment, fe, end, &tangent, options).status, IntegrationStatus::ok);
        const Matrix6 numerical = numerical_tangent(law, start, increment, fe, options);
        EXPECT_LT((tangent - numerical).norm() / numerical.norm(), 1e-5)
          << "axial " << axial << " step x" << scale << " fe " << fe;
      }
  }
}

TEST(ChangHicher, ConsistentTangentOfASubsteppedIncrement)
{
  // An increment that the law splits into sub-steps hands back the derivative of its end stress
  // through all of them (the chain rule through each sub-step's start state), not the last
  // sub-step's own tangent: an FE Newton on it converges quadratically where points sub-step.
  // Loading fifty usual steps at once, early in hardening and near the peak, with and without
  // erosion, so that every start-state term acts (each one left out errs by 0.5 % to 99 %;
  // the last sub-step's tangent by 1 % to 3.4 %).
  const ChangHicherIntegrator law(seed);
  // The differences see the sub-steps' sizes move with the strain as well, by ∝ the tolerance
  // (1.5e-4 at 1e-5, 1e-5 at 1e-6, measured); at 1e-7 that is below 3e-5.
  IntegrationOptions options;
  options.tolerance = 1e-7;
  for (const double axial : {0.004, 0.02})
    for (const double fe : {0.0, 0.002})
    {
      const ChangHicherPointState start = sheared_state(law, axial, 40);
      const Vector6 increment = 50 * (Vector6() << 2e-5, -6e-6, -8e-6, 3e-6, -2e-6, 1e-6).finished();
      ChangHicherPointState end;
      Matrix6 tangent;
      const IntegrationReport report = law.integrate_substepped(start, increment, fe, end, &tangent, options);
      ASSERT_EQ(report.status, IntegrationStatus::ok);
      EXPECT_GE(report.substeps, 6) << "axial " << axial << " fe " << fe;
      EXPECT_EQ(end.tangent, tangent);  // the next step predicts with the whole increment's
      const Matrix6 numerical = numerical_tangent(law, start, increment, fe, options, true);
      EXPECT_LT((tangent - numerical).norm() / numerical.norm(), 1e-4)
        << "axial " << axial << " fe " << fe << " substeps " << report.substeps << "\n" << tangent << "\n" << numerical;
    }
}

TEST(ChangHicher, RotatedLoadingGivesTheRotatedResponse)
{
  // Objectivity up to the rule's anisotropy: rotating a triaxial path rotates the stress
  // response. The 37-plane rule is exact to degree 11, so the difference is small but not zero;
  // a rotation by a symmetry of the rule (90° about an axis) must be exact.
  const ChangHicherIntegrator law(seed);
  auto run = [&](const Matrix3 &rotation) {
    ChangHicherPointState state = law.initial_state(isotropic(100e3), seed.e0), next;
    const Matrix3 strain = rotation * Vector3(1e-4, -5e-6, -5e-6).asDiagonal() * rotation.transpose();
    for (int i = 0; i < 40; ++i)
    {
      EXPECT_EQ(law.integrate_substepped(state, strain_voigt(strain), 0.0, next, nullptr).status, IntegrationStatus::ok);
      state = next;
    }
    return stress_tensor(state.stress);
  };
  const Matrix3 reference = run(Matrix3::Identity());
  const Matrix3 quarter = Eigen::AngleAxisd(M_PI / 2, Vector3::UnitZ()).toRotationMatrix();
  EXPECT_LT((quarter.transpose() * run(quarter) * quarter - reference).norm(), 1e-8 * reference.norm());
  const Matrix3 general = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  const Matrix3 back = general.transpose() * run(general) * general;
  const double relative = (back - reference).norm() / reference.norm();
  EXPECT_LT(relative, 2e-2);  // the rule's own directional error, measured ~1e-3
  EXPECT_GT(relative, 0.0);
}

TEST(ChangHicher, ReducedStrengthRelaxesAStateReachedAtFullStrength)
{
  // A strength reduction from the current state (the limit-point continuation) integrates from a
  // state the full-strength law reached near its asymptotes: a plane mobilised beyond the reduced
  // tan Φ_p. The frictions move to the reduced ones over the sub-steps, as fe does under erosion.
  ChangHicherParameters parameters = seed;
  const ChangHicherIntegrator full(parameters);
  ChangHicherPointState state = full.initial_state(isotropic(20e3), seed.e0), next;
  const Vector6 shear = (Vector6() << 2e-5, -2e-5, 0, 0, 0, 0).finished();
  for (int step = 0; step < 400; ++step)
  {
    ASSERT_EQ(full.integrate_substepped(state, shear, 0.0, next, nullptr).status, IntegrationStatus::ok);
    state = next;
  }
  ASSERT_GT(full.max_mobilised_ratio(state), 0.9);
  double previous_deviator = state.stress[0] - state.stress[1];
  for (const double factor : {1.05, 1.25, 1.5, 2.0, 3.0})
  {
    ChangHicherParameters reduced_parameters = parameters;
    reduced_parameters.phi_mu_deg = std::atan(std::tan(parameters.phi_mu_deg * M_PI / 180) / factor) * 180 / M_PI;
    reduced_parameters.phi_0_deg = std::atan(std::tan(parameters.phi_0_deg * M_PI / 180) / factor) * 180 / M_PI;
    const ChangHicherIntegrator reduced(reduced_parameters);
    ChangHicherPointState relaxed;
    Matrix6 tangent;
    ASSERT_EQ(reduced.integrate_substepped(state, Vector6::Zero(), 0.0, relaxed, &tangent).status, IntegrationStatus::ok)
      << "F = " << factor;
    EXPECT_LT(reduced.max_mobilised_ratio(relaxed), 1.0) << "F = " << factor;
    const double deviator = relaxed.stress[0] - relaxed.stress[1];
    EXPECT_LT(deviator, previous_deviator) << "F = " << factor;  // a weaker law carries less shear
    previous_deviator = deviator;
    EXPECT_NEAR(relaxed.tan_phi_mu, std::tan(reduced_parameters.phi_mu_deg * M_PI / 180), 1e-14);
    EXPECT_TRUE(tangent.allFinite());
  }
  // At full strength nothing changes: the frictions it carries are its own.
  ChangHicherPointState same;
  ASSERT_EQ(full.integrate_substepped(state, Vector6::Zero(), 0.0, same, nullptr).status, IntegrationStatus::ok);
  EXPECT_LT((same.stress - state.stress).norm(), 1e-6 * state.stress.norm());
}
