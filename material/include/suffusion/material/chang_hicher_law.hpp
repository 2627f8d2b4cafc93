#pragma once
// The erosion-aware Chang–Hicher law (chang_hicher.hpp) behind the MaterialLaw interface: each
// point's increment is ChangHicherLaw::integrate_substepped, its state a ChangHicherState.

#include "suffusion/material/chang_hicher.hpp"
#include "suffusion/material/law_base.hpp"

#include <array>

namespace suffusion::material
{
class ChangHicherMaterialState final : public LawState<ChangHicherMaterialState>
{
public:
  const Vector6 &stress() const override { return point_.stress; }
  double void_ratio() const override { return point_.void_ratio; }
  /// The plane sliding as a strain: (2/l) Σ_α w_α Δ^p_α, which equals the equivalent strain
  /// √(2/3 ε:ε) of an affine isochoric strain to a few per cent (material/README.md).
  double plastic_measure() const override { return plastic_measure_; }
  /// The law's own state.
  const ChangHicherState &point() const { return point_; }

private:
  friend class ChangHicherMaterial;
  ChangHicherState point_;
  double plastic_measure_ = 0;
};

class ChangHicherMaterial final : public MaterialLaw
{
public:
  /// Throws std::invalid_argument where ChangHicherLaw does.
  explicit ChangHicherMaterial(const ChangHicherParameters &parameters);
  const ChangHicherLaw &law() const { return law_; }

  std::string model() const override { return "chang-hicher"; }
  bool hardens_to_asymptote() const override { return true; }
  /// Measured in suffusion-fe's default scene (2x37 planes, tolerance 1e-4): 312 s of updates
  /// over 1,872 fill points against 54 s of assembly over 4,068 points, a ratio of 12.6.
  double relative_update_cost() const override { return 12.0; }
  /// A virgin state at the stress with the card's e0 as its void ratio.
  std::unique_ptr<MaterialState> create_state(const Vector6 &stress) const override;
  BatchReport integrate(const PointBatch &batch) const override;
  Matrix6 elastic_tangent(const MaterialState &state) const override;
  /// Φ_μ and Φ_0 with their tangents divided by the factor; a new law.
  std::unique_ptr<MaterialLaw> with_strength_reduced(double factor) const override;

private:
  /// (2/l) Σ w Δ^p of a state (ChangHicherMaterialState::plastic_measure).
  double plastic_measure(const ChangHicherState &point) const;

  ChangHicherLaw law_;
  std::array<double, max_planes> sliding_weights_{};  ///< 2 w_α / l
  /// A structure's Newton iterate may ask a point for an increment it cannot follow (beyond an
  /// asymptote): such points usually need ever smaller sub-steps and fail at the end. Past
  /// 1/4096 of the increment the point rejects the iterate at once and the line search shortens
  /// it; the point driver keeps the law's 1/100,000. Set once, read by every update.
  IntegrationOptions options_;
};
}  // namespace suffusion::material
