#pragma once
// The meeting point of the FE application and the material library, and the one place where
// their conventions are converted: deal.II works tension positive with tensors, the laws
// compression positive in Voigt order 11 22 33 12 13 23 with engineering shears (voigt.hpp).
// Plane strain hands the laws ε_zz = ε_xz = ε_yz = 0 and keeps their σ_zz.
//
// The application never knows which law it drives: a material id maps to a MaterialLaw, and each
// quadrature point keeps MaterialStates that only its law reads.

#include "suffusion/fe/scene.hpp"

#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <suffusion/material/law.hpp>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace suffusion::fe
{
using material::Matrix6;
using material::Vector6;

/// What one quadrature point carries (stored in deal.II's CellDataStorage).
struct QuadraturePointData
{
  std::unique_ptr<material::MaterialState> converged;  ///< at the start of the current step
  std::unique_ptr<material::MaterialState> trial;      ///< the current Newton iterate's end state
  std::unique_ptr<material::MaterialState> reference;  ///< strength reduction's last holding state
  std::unique_ptr<material::MaterialState> saved;      ///< where a strength reduction started
  double eroded_fraction = 0;                          ///< fe at the end of the current step
  double hydrostatic_pressure = 0;  ///< the part of u_w that grows with the self weight [Pa]
  double suction = 0;               ///< the part of −u_w present from the start [Pa]
  double unit_weight = 0;    ///< dry or saturated, by the phreatic surface [N/m³]
  std::array<double, 3> position{};  ///< where the point is (x, y[, z])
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
  /// Whether any law hardens towards an asymptote (see MaterialLaw::hardens_to_asymptote).
  bool any_hardens_to_asymptote() const;
  /// The internal variables of all the laws (MaterialLaw::internal_variable_names), each once.
  std::vector<std::string> internal_variable_names() const;
  /// "id: model" for the log.
  std::string description() const;

private:
  MaterialSet() = default;
  std::map<dealii::types::material_id, std::shared_ptr<const material::MaterialLaw>> laws_;
};

/// The strain of a deal.II symmetric gradient (tension positive) in the laws' convention.
template <int dim>
Vector6 material_strain(const dealii::SymmetricTensor<2, dim> &strain);

/// The strain components a displacement field in `dim` dimensions can produce, in the laws'
/// convention: 11 22 12 in plane strain, all six in 3D. Assembly works in this space so that
/// plane strain does not carry the three components that are zero.
template <int dim>
struct StrainSpace
{
  static constexpr int size = dim == 2 ? 3 : 6;
  using Vector = Eigen::Matrix<double, size, 1>;
  using Matrix = Eigen::Matrix<double, size, size>;
  /// Their places in the laws' Voigt vectors.
  static constexpr int voigt(int a) { return dim == 2 ? (a == 2 ? 3 : a) : a; }

  /// The strain of a shape function of displacement component `component` with gradient
  /// `gradient` (deal.II, tension positive) in the laws' convention (engineering shears).
  static Vector shape_strain(unsigned int component, const dealii::Tensor<1, dim> &gradient)
  {
    Vector strain;
    for (int a = 0; a < size; ++a)
    {
      const unsigned int i = material::voigt_row[voigt(a)], j = material::voigt_column[voigt(a)];
      strain[a] = -((component == i ? gradient[j] : 0.0) + (i != j && component == j ? gradient[i] : 0.0));
    }
    return strain;
  }
  static Vector restrict(const Vector6 &stress)
  {
    Vector part;
    for (int a = 0; a < size; ++a)
      part[a] = stress[voigt(a)];
    return part;
  }
  static Matrix restrict(const Matrix6 &tangent)
  {
    Matrix part;
    for (int a = 0; a < size; ++a)
      for (int b = 0; b < size; ++b)
        part(a, b) = tangent(voigt(a), voigt(b));
    return part;
  }
};

/// The 3×3 effective stress of a law (compression positive) in deal.II's convention (tension
/// positive), always three-dimensional so that plane strain keeps σ_zz.
dealii::SymmetricTensor<2, 3> continuum_stress(const Vector6 &stress);
}  // namespace suffusion::fe
