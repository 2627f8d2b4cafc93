#pragma once
// Mixed strain/stress control of one material point (what MFront's MTest does): each of the six
// components is either strain-controlled (its increment is given) or stress-controlled (its end
// value is given, and the strain that reaches it is solved for with the consistent tangent).

#include "suffusion/material/chang_hicher_integrator.hpp"

#include <array>

namespace suffusion::material
{
struct ControlledStep
{
  std::array<bool, 6> stress_controlled{};  ///< per Voigt component
  Vector6 strain_increment = Vector6::Zero();  ///< used where strain-controlled
  Vector6 stress_end = Vector6::Zero();        ///< used where stress-controlled
  double eroded_fraction_end = 0;
};

/// A material point driven through controlled steps, with step cut-back.
class MaterialPoint
{
public:
  MaterialPoint(const ChangHicherIntegrator &law, const ChangHicherPointState &state);

  /// Applies one step, halving it (and the remainder) where the law or the mixed-control
  /// iteration does not converge. Returns false when even a step of `min_fraction` of the
  /// requested one finds no equilibrium: the point has failed, and its state is the last
  /// equilibrium reached.
  bool apply(const ControlledStep &step, double min_fraction = 1.0 / 4096);

  const ChangHicherPointState &state() const { return state_; }
  const Vector6 &strain() const { return strain_; }  ///< total strain since the start
  const Matrix6 &tangent() const { return tangent_; }
  long updates() const { return updates_; }          ///< calls of the one-step integrator
  double tolerance = 0;                               ///< 0 takes the card's
  int max_substeps = 0;                               ///< per increment; 0 takes the law's default

private:
  /// One attempt at a (partial) step from the current state; false if it did not converge.
  bool attempt(const ControlledStep &step, ChangHicherPointState &end, Vector6 &strain_increment);

  const ChangHicherIntegrator &law_;
  ChangHicherPointState state_;
  Vector6 strain_ = Vector6::Zero();
  Matrix6 tangent_;
  long updates_ = 0;
};
}  // namespace suffusion::material
