#pragma once
// The meeting point of the FE application and the material library, and the one place where
// their conventions are converted: deal.II works tension positive with tensors, the laws
// compression positive in Voigt order 11 22 33 12 13 23 with engineering shears (voigt.hpp).
// Plane strain hands the laws ε_zz = ε_xz = ε_yz = 0 and keeps their σ_zz.
//
// The application never knows which law it drives: a material id maps to a MaterialLaw, and each
// quadrature point keeps MaterialStates that only its law reads.

#include "scene.h"

#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <suffusion/material/law.hpp>

#include <map>
#include <memory>

namespace suffusion::fe
{
using material::Matrix6;
using material::Vector6;

/// What one quadrature point carries (stored in deal.II's CellDataStorage).
struct QuadraturePointData
{
  std::unique_ptr<material::MaterialState> converged;  ///< at the start of the current step
  std::unique_ptr<material::MaterialState> trial;      ///< the current Newton iterate's end state
  std::unique_ptr<material::MaterialState> reference;  ///< strength reduction returns here
  double eroded_fraction = 0;                          ///< fe at the end of the current step
};

/// The law of every material id, built from the scene's cards; and a copy of the set with every
/// strength divided by a factor (strength reduction).
class MaterialSet
{
public:
  /// Reads and checks the cards; throws SceneError naming the scene, the entry and the card.
  explicit MaterialSet(const Scene &scene);
  MaterialSet with_strength_reduced(double factor) const;

  const material::MaterialLaw &law(dealii::types::material_id id) const { return *laws_.at(id); }
  bool has(dealii::types::material_id id) const { return laws_.count(id) != 0; }
  /// "id: model" for the log.
  std::string description() const;

private:
  MaterialSet() = default;
  std::map<dealii::types::material_id, std::shared_ptr<const material::MaterialLaw>> laws_;
};

/// The strain of a deal.II symmetric gradient (tension positive) in the laws' convention.
template <int dim>
Vector6 material_strain(const dealii::SymmetricTensor<2, dim> &strain);

/// The 3×3 effective stress of a law (compression positive) in deal.II's convention (tension
/// positive), always three-dimensional so that plane strain keeps σ_zz.
dealii::SymmetricTensor<2, 3> continuum_stress(const Vector6 &stress);
}  // namespace suffusion::fe
