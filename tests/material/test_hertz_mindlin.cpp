// The Hertz–Mindlin card option: contact stiffness k = k0 (f_n / (G_g l²))^n with a floor.

#include "suffusion/material/chang_hicher_integrator.hpp"

#include "law_fixtures.hpp"
#include "load_tests.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>

using namespace suffusion::material;
using namespace suffusion::material::testing;

namespace
{
/// Quartz grains (G_g = 29 GPa), Hertz's exponent, k_n0 chosen so that k_n at 100 kPa is the
/// seed's linear 250 MPa · l, and k_p = (k_p/k_n0) k_n0 kept at the seed's 250 MPa · l.
ChangHicherParameters hertz_mindlin_card()
{
  ChangHicherParameters p;
  p.contact_elasticity = "hertz-mindlin";
  p.grain_shear_modulus = 29e9;
  p.hertz_exponent = 1.0 / 3.0;
  const double l = p.branch_length, force_at_100kpa = 3 * 100e3 * l * l / p.contact_density;
  p.kn_over_d = 250e6 / std::pow(force_at_100kpa / (p.grain_shear_modulus * l * l), p.hertz_exponent);
  p.kp_over_kn = 250e6 / p.kn_over_d;
  return p;
}

/// (N/V) l² k_n / 9 at the isotropic normal force f_n = 3 c p, at e0 (where N/V = ρ/l³).
double expected_bulk(const ChangHicherParameters &p, double mean_stress_value)
{
  const double l = p.branch_length;
  const double force = std::max(3 * mean_stress_value * l * l / p.contact_density,
                                3 * p.p_floor * l * l / p.contact_density);
  const double kn = p.kn_over_d * l * std::pow(force / (p.grain_shear_modulus * l * l), p.hertz_exponent);
  return p.contact_density / l * kn / 9.0;
}
}  // namespace

TEST(HertzMindlin, IsotropicBulkModulusGrowsWithTheContactForce)
{
  const ChangHicherParameters p = hertz_mindlin_card();
  const ChangHicherIntegrator law(p);
  for (const double pressure : {50e3, 100e3, 200e3})
  {
    const Matrix6 tangent = law.elastic_tangent(isotropic(pressure), p.e0);
    const double bulk = tangent.topLeftCorner<3, 3>().sum() / 9.0;
    EXPECT_NEAR(bulk, expected_bulk(p, pressure), 1e-9 * bulk) << pressure;
  }
  // K ∝ p^n: four times the pressure, 4^(1/3) times the stiffness.
  const auto bulk_at = [&](double pressure) { return law.elastic_tangent(isotropic(pressure), p.e0).topLeftCorner<3, 3>().sum(); };
  EXPECT_NEAR(bulk_at(200e3) / bulk_at(50e3), std::cbrt(4.0), 1e-9);
  // At 100 kPa it equals the seed's linear contacts, by the choice of k_n0.
  const ChangHicherIntegrator linear{ChangHicherParameters{}};
  const double linear_bulk = linear.elastic_tangent(isotropic(100e3), p.e0).topLeftCorner<3, 3>().sum();
  EXPECT_NEAR(bulk_at(100e3), linear_bulk, 1e-9 * linear_bulk);
}

TEST(HertzMindlin, TheFloorKeepsTheStiffnessAtZeroStressFinite)
{
  const ChangHicherParameters p = hertz_mindlin_card();
  const ChangHicherIntegrator law(p);
  const Matrix6 at_zero = law.elastic_tangent(Vector6::Zero(), p.e0);
  ASSERT_TRUE(at_zero.allFinite());
  const double bulk = at_zero.topLeftCorner<3, 3>().sum() / 9.0;
  EXPECT_NEAR(bulk, expected_bulk(p, p.p_floor), 1e-9 * bulk);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6>(at_zero).eigenvalues().minCoeff(), 0);
}

TEST(HertzMindlin, IsotropicCompressionFromZeroStressFollowsTheHertzCurve)
{
  // Under isotropic compression no plane slides and every plane carries f_n = 3 c p, so the
  // volume strain is ε_v = (3/l) ∫₀^f df/k_n exactly, whatever the steps: the end mean stress
  // follows from inverting that integral (here by bisection) at the end void ratio.
  const ChangHicherParameters p = hertz_mindlin_card();
  const ChangHicherIntegrator law(p);
  const double l = p.branch_length, n = p.hertz_exponent, reference = p.grain_shear_modulus * l * l;
  const double k0 = p.kn_over_d * l, floor_force = 3 * p.p_floor * l * l / p.contact_density;
  const double floor_compliance = std::pow(reference / floor_force, n) / k0;
  const auto displacement = [&](double f) {  // ∫₀^f df/k_n
    if (f <= floor_force)
      return f * floor_compliance;
    return floor_force * floor_compliance +
           std::pow(reference, n) / (k0 * (1 - n)) * (std::pow(f, 1 - n) - std::pow(floor_force, 1 - n));
  };
  for (const double volume_strain : {1e-4, 1e-3})
  {
    ChangHicherPointState state = law.initial_state(Vector6::Zero(), p.e0), next;
    const Vector6 step = (Vector6() << 1, 1, 1, 0, 0, 0).finished() * (volume_strain / 3 / 20);
    for (int i = 0; i < 20; ++i)
    {
      ASSERT_EQ(law.integrate_substepped(state, step, 0.0, next, nullptr).status, IntegrationStatus::ok);
      state = next;
    }
    double low = 0, high = 1;
    while (displacement(high) < l * volume_strain / 3)
      high *= 2;
    for (int i = 0; i < 200; ++i)
      (displacement(0.5 * (low + high)) < l * volume_strain / 3 ? low : high) = 0.5 * (low + high);
    const double e = (1 + p.e0) * std::exp(-volume_strain) - 1;
    const double scale = l * l / p.contact_density * (1 + e) * e / ((1 + p.e0) * p.e0);
    const double expected = 0.5 * (low + high) / (3 * scale);
    EXPECT_NEAR(mean_stress(state.stress), expected, 1e-7 * expected) << volume_strain;
    EXPECT_NEAR(state.void_ratio, e, 1e-12);
  }
}

TEST(HertzMindlin, ConsistentTangentMatchesFiniteDifferencesInThePlasticRegime)
{
  const ChangHicherIntegrator law(hertz_mindlin_card());
  const ChangHicherPointState start = sheared_state(law, 0.004, 40);
  ASSERT_GT(law.max_mobilised_ratio(start), 0.5);
  const Vector6 increment = (Vector6() << 2e-5, -6e-6, -8e-6, 3e-6, -2e-6, 1e-6).finished();
  IntegrationOptions options;
  options.tolerance = 1e-2;  // one step: the tangent is then exactly consistent
  for (const double fe : {0.0, 0.002})  // with erosion the void-ratio coupling acts too
  {
    ChangHicherPointState end;
    Matrix6 tangent;
    ASSERT_EQ(law.integrate(start, increment, fe, end, &tangent, options).status, IntegrationStatus::ok);
    const Matrix6 numerical = numerical_tangent(law, start, increment, fe, options);
    EXPECT_LT((tangent - numerical).norm() / numerical.norm(), 1e-5) << "fe " << fe << "\n" << tangent << "\n" << numerical;
  }
}

TEST(HertzMindlin, ConsistentTangentOfASubsteppedIncrement)
{
  // As ChangHicher.ConsistentTangentOfASubsteppedIncrement, with the start terms of the
  // hypoelastic shear increment in the chain as well.
  const ChangHicherIntegrator law(hertz_mindlin_card());
  const ChangHicherPointState start = sheared_state(law, 0.004, 40);
  const Vector6 increment = 50 * (Vector6() << 2e-5, -6e-6, -8e-6, 3e-6, -2e-6, 1e-6).finished();
  IntegrationOptions options;
  options.tolerance = 1e-7;  // the sub-steps' sizes move with the strain by ∝ the tolerance
  for (const double fe : {0.0, 0.002})
  {
    ChangHicherPointState end;
    Matrix6 tangent;
    const IntegrationReport report = law.integrate_substepped(start, increment, fe, end, &tangent, options);
    ASSERT_EQ(report.status, IntegrationStatus::ok);
    EXPECT_GE(report.substeps, 6) << "fe " << fe;
    const Matrix6 numerical = numerical_tangent(law, start, increment, fe, options, true);
    EXPECT_LT((tangent - numerical).norm() / numerical.norm(), 1e-4) << "fe " << fe << " substeps " << report.substeps;
  }
}

TEST(HertzMindlin, DrainedTriaxialKeepsThePlasticStrength)
{
  // The contact elasticity changes the pre-peak stiffness, not the strength: with k_n at 100 kPa
  // equal to the linear card's, a drained triaxial at 100 kPa peaks at nearly the same η.
  const auto peak = [](const ChangHicherParameters &p) {
    LoadTestOptions options;
    options.axial_strain = 0.05;
    options.steps = 250;
    const LoadTestResult result = run_load_test(ChangHicherIntegrator(p), "drained-triaxial", options);
    EXPECT_FALSE(result.failed) << result.failure_reason;
    double largest = 0;
    for (const LoadRecord &record : result.records)
    {
      EXPECT_TRUE(record.stress.allFinite());
      largest = std::max(largest, stress_ratio(record.stress));
    }
    return largest;
  };
  const double hertz = peak(hertz_mindlin_card()), linear = peak(ChangHicherParameters{});
  EXPECT_GT(hertz, 0.8);
  // Measured 0.05 % apart; the elastic compaction differs a little, and with it e and
  // tan Φ_p = (e_c/e)^m tan Φ_μ.
  EXPECT_NEAR(hertz, linear, 0.005 * linear);
  RecordProperty("peak_eta_hertz_mindlin", std::to_string(hertz));
  RecordProperty("peak_eta_linear", std::to_string(linear));
}
