#pragma once
// Helpers shared by the law's tests: isotropic stresses, a sheared start state and the central
// finite-difference tangent that the consistent tangent is checked against.

#include "suffusion/material/chang_hicher_integrator.hpp"

#include <gtest/gtest.h>

namespace suffusion::material::testing
{
inline Vector6 isotropic(double p) { return (Vector6() << p, p, p, 0, 0, 0).finished(); }

/// The state after a drained-triaxial-like strain path from p0 into the plastic regime.
inline ChangHicherPointState sheared_state(const ChangHicherIntegrator &law, double axial, int steps, double p0 = 100e3)
{
  ChangHicherPointState state = law.initial_state(isotropic(p0), law.parameters().e0), next;
  const Vector6 increment = (Vector6() << axial / steps, -0.05 * axial / steps, -0.05 * axial / steps, 0, 0, 0).finished();
  for (int i = 0; i < steps; ++i)
  {
    EXPECT_EQ(law.integrate_substepped(state, increment, 0.0, next, nullptr).status, IntegrationStatus::ok);
    state = next;
  }
  return state;
}

/// Central differences of the end stress with respect to the strain, of the one-step integrator
/// or, with `substepped`, of the sub-stepping one.
inline Matrix6 numerical_tangent(const ChangHicherIntegrator &law, const ChangHicherPointState &start,
                                 const Vector6 &increment, double fe, const IntegrationOptions &options,
                                 bool substepped = false)
{
  Matrix6 numerical;
  const double h = 1e-9;
  const auto integrate = [&](const Vector6 &strain, ChangHicherPointState &end) {
    return substepped ? law.integrate_substepped(start, strain, fe, end, nullptr, options)
                      : law.integrate(start, strain, fe, end, nullptr, options);
  };
  for (int j = 0; j < 6; ++j)
  {
    Vector6 plus = increment, minus = increment;
    plus[j] += h;
    minus[j] -= h;
    ChangHicherPointState end_plus, end_minus;
    EXPECT_EQ(integrate(plus, end_plus).status, IntegrationStatus::ok);
    EXPECT_EQ(integrate(minus, end_minus).status, IntegrationStatus::ok);
    numerical.col(j) = (end_plus.stress - end_minus.stress) / (2 * h);
  }
  return numerical;
}
}  // namespace suffusion::material::testing
