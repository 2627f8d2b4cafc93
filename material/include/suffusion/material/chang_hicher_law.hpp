#pragma once
// The erosion-aware Chang–Hicher law behind the MaterialLaw interface: each point's increment is
// ChangHicherIntegrator::integrate_substepped, its state a ChangHicherPointState.

#include "suffusion/material/card_schema.hpp"
#include "suffusion/material/chang_hicher_integrator.hpp"
#include "suffusion/material/law_base.hpp"

#include <array>

namespace suffusion::material
{
class ChangHicherState final : public LawState<ChangHicherState>
{
public:
  const Vector6 &stress() const override { return point_.stress; }
  double void_ratio() const override { return point_.void_ratio; }
  /// The plane sliding as a strain: (2/l) Σ_α w_α Δ^p_α, which equals the equivalent strain
  /// √(2/3 ε:ε) of an affine isochoric strain to a few per cent (material/docs/design.md).
  double plastic_measure() const override { return plastic_measure_; }
  /// The integrator's own state.
  const ChangHicherPointState &point() const { return point_; }
  /// How many planes slid in the step that ended here.
  int yielding_planes() const { return yielding_planes_; }

private:
  friend class ChangHicherLaw;
  ChangHicherPointState point_;
  double plastic_measure_ = 0;
  int yielding_planes_ = 0;
};

class ChangHicherLaw final : public MaterialLaw
{
public:
  using Parameters = ChangHicherParameters;
  /// The card's keys (law_registry.hpp).
  static const CardSchema<Parameters> &card_schema();

  /// Throws std::invalid_argument where ChangHicherIntegrator does.
  explicit ChangHicherLaw(const ChangHicherParameters &parameters);
  const ChangHicherIntegrator &integrator() const { return integrator_; }

  std::string model() const override { return "chang-hicher"; }
  bool hardens_to_asymptote() const override { return true; }
  /// An update with its tangent and sub-steps costs about twelve times a point's assembly in the
  /// FE application (its default scene, 2×37 planes): the weight that balances its partition.
  double relative_update_cost() const override { return 12.0; }
  /// A virgin state at the stress with the card's e0 as its void ratio.
  std::unique_ptr<MaterialState> create_state(const Vector6 &stress) const override;
  BatchReport integrate(const PointBatch &batch) const override;
  Matrix6 elastic_tangent(const MaterialState &state) const override;
  /// Φ_μ and Φ_0 with their tangents divided by the factor; a new law.
  std::unique_ptr<MaterialLaw> with_strength_reduced(double factor) const override;
  /// The largest mobilised ratio r / tan Φ_p over the planes (1: a plane at its asymptote) and
  /// the number of planes that slid in the last step.
  std::vector<std::string> internal_variable_names() const override;
  void internal_variables(const MaterialState &state, double *values) const override;

private:
  /// (2/l) Σ w Δ^p of a state (ChangHicherState::plastic_measure).
  double plastic_measure(const ChangHicherPointState &point) const;

  ChangHicherIntegrator integrator_;
  std::array<double, max_planes> sliding_weights_{};  ///< 2 w_α / l
  /// A structure's Newton iterate may ask a point for an increment it cannot follow (beyond an
  /// asymptote): such points need ever smaller sub-steps and fail at the end. Past 1/4096 of the
  /// increment the point rejects the iterate at once and the structure's line search shortens
  /// it; the point driver keeps the integrator's 1/100,000.
  IntegrationOptions options_;
};
}  // namespace suffusion::material
