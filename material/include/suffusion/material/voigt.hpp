#pragma once
// Sign and ordering conventions of the material library, in one place.
//
// - Soil mechanics signs: compression positive for stress and strain.
// - Voigt order 11, 22, 33, 12, 13, 23 (as Abaqus UMATs); stresses plain, strains with
//   engineering shears (γ12 = 2 ε12), so that σ·ε is the work and the tangent D maps one to the other.
// - SI units: Pa, m, N.

#include <Eigen/Core>

namespace suffusion::material
{
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// The six Voigt entries' (row, column) pairs.
constexpr int voigt_row[6] = {0, 1, 2, 0, 0, 1};
constexpr int voigt_column[6] = {0, 1, 2, 1, 2, 2};

/// Mean stress p = tr σ / 3.
inline double mean_stress(const Vector6 &stress)
{
  return (stress[0] + stress[1] + stress[2]) / 3.0;
}

/// Volumetric strain tr ε.
inline double volumetric_strain(const Vector6 &strain)
{
  return strain[0] + strain[1] + strain[2];
}

/// Deviatoric stress q = sqrt(3 J2).
double deviatoric_stress(const Vector6 &stress);

/// The 3×3 symmetric stress tensor of a Voigt stress vector.
Matrix3 stress_tensor(const Vector6 &stress);

/// The Voigt stress vector of a symmetric 3×3 tensor.
Vector6 stress_voigt(const Matrix3 &stress);

/// The 3×3 strain tensor of an engineering-shear Voigt strain vector.
Matrix3 strain_tensor(const Vector6 &strain);

/// The engineering-shear Voigt vector of a symmetric strain tensor.
Vector6 strain_voigt(const Matrix3 &strain);
}  // namespace suffusion::material
