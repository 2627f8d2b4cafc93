#pragma once
// The per-plane algebra of the Chang–Hicher integrator, shared by its source files: the static
// hypothesis's spread matrix P(m), the force on one plane, and the sums over the planes written
// so that the compiler keeps two planes in one SSE2 packet. Internal to material/src/chang_hicher.

#include "suffusion/material/voigt.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>

namespace suffusion::material::chang_hicher
{
/// P(m) with (σ m)_i = Σ_a P_ia σ_a for a Voigt stress, so that Pᵀ δ = sym(m ⊗ δ) with
/// engineering shears: one matrix carries the static hypothesis and its dual kinematics.
inline Eigen::Matrix<double, 3, 6> spread_matrix(const Vector3 &m)
{
  Eigen::Matrix<double, 3, 6> p = Eigen::Matrix<double, 3, 6>::Zero();
  p(0, 0) = m[0], p(0, 3) = m[1], p(0, 4) = m[2];
  p(1, 1) = m[1], p(1, 3) = m[0], p(1, 5) = m[2];
  p(2, 2) = m[2], p(2, 4) = m[0], p(2, 5) = m[1];
  return p;
}

inline const Vector6 voigt_identity = (Vector6() << 1, 1, 1, 0, 0, 0).finished();

/// de/dΔε at a step's end from its start's, the step taking `fraction` of the increment's strain:
/// ln(1+e) = ln v − ln(1−fe) and ln v moves by −fraction tr Δε (fe does not depend on the strain).
inline Eigen::Matrix<double, 1, 6> void_ratio_sensitivity(const Eigen::Matrix<double, 1, 6> &start, double void_ratio_start,
                                                   double void_ratio_end, double fraction)
{
  return (1 + void_ratio_end) * (start / (1 + void_ratio_start) - fraction * voigt_identity.transpose());
}

/// The contact force on one plane of dual m and normal n at a stress s: f = c s m (the caller
/// passes c s, scaled once for all planes), its normal part f_n = f·n, the tangential vector
/// f − f_n n and its magnitude T. The per-plane loops inline it, and the compiler turns them
/// into packets of planes.
struct PlaneForce
{
  double normal, x, y, z, shear;
};

inline PlaneForce plane_force(const Vector6 &cs, double m0, double m1, double m2, double n0, double n1, double n2)
{
  const double fx = cs[0] * m0 + cs[3] * m1 + cs[4] * m2;
  const double fy = cs[3] * m0 + cs[1] * m1 + cs[5] * m2;
  const double fz = cs[4] * m0 + cs[5] * m1 + cs[2] * m2;
  const double fn = fx * n0 + fy * n1 + fz * n2;
  const double tx = fx - fn * n0, ty = fy - fn * n1, tz = fz - fn * n2;
  return {fn, tx, ty, tz, std::sqrt(tx * tx + ty * ty + tz * tz)};
}

/// sym(m ⊗ x) with engineering shears, P(m)ᵀ x, for every plane at once (rows are planes), with
/// P's two non-zeros per column spelled out.
template <int Planes>
Eigen::Array<double, Planes, 6> symmetric_products(const Eigen::Array<double, Planes, 3> &m,
                                                   const Eigen::Array<double, Planes, 3> &x)
{
  Eigen::Array<double, Planes, 6> v;
  v.col(0) = m.col(0) * x.col(0);
  v.col(1) = m.col(1) * x.col(1);
  v.col(2) = m.col(2) * x.col(2);
  v.col(3) = m.col(0) * x.col(1) + m.col(1) * x.col(0);
  v.col(4) = m.col(0) * x.col(2) + m.col(2) * x.col(0);
  v.col(5) = m.col(1) * x.col(2) + m.col(2) * x.col(1);
  return v;
}

/// Σ_k x(k, a) y(k, b) over the first `lanes` planes (rows; an even number): the sums over the
/// planes of products of per-plane columns. Two planes make one SSE2 packet, and a block of up to
/// 2×3 entries keeps its partial sums in registers and shares its loads. Eigen's lazy product is
/// fast only with the number of planes fixed at compile time, not over the rule's run-time count.
template <int Planes, int Left, int Right>
Eigen::Matrix<double, Left, Right> plane_sums(const Eigen::Array<double, Planes, Left> &x,
                                              const Eigen::Array<double, Planes, Right> &y, int lanes)
{
  // Every column of a fixed-size array with an even number of rows starts on a packet boundary.
  static_assert(Planes % 2 == 0, "plane columns must be whole packets");
  using Packet = Eigen::Map<const Eigen::Array2d, Eigen::Aligned16>;
  constexpr int left_block = Left % 2 == 0 ? 2 : Left;
  constexpr int right_block = Right % 3 == 0 ? 3 : Right;
  Eigen::Matrix<double, Left, Right> sums;
  for (int a0 = 0; a0 < Left; a0 += left_block)
    for (int b0 = 0; b0 < Right; b0 += right_block)
    {
      Eigen::Array2d partial[left_block][right_block];
      for (int a = 0; a < left_block; ++a)
        for (int b = 0; b < right_block; ++b)
          partial[a][b].setZero();
      for (int k = 0; k < lanes; k += 2)
        for (int a = 0; a < left_block; ++a)
        {
          const Eigen::Array2d x_pair = Packet(&x(k, a0 + a));
          for (int b = 0; b < right_block; ++b)
            partial[a][b] += x_pair * Packet(&y(k, b0 + b));
        }
      for (int a = 0; a < left_block; ++a)
        for (int b = 0; b < right_block; ++b)
          sums(a0 + a, b0 + b) = partial[a][b].sum();
    }
  return sums;
}

/// Σ_k P(m_k)ᵀ x_k = Σ_k sym(m_k ⊗ x_k) (engineering shears) over the first `lanes` planes, from
/// the nine sums Σ_k m_p x_i.
template <int Planes>
Vector6 spread_sum(const Eigen::Array<double, Planes, 3> &m, const Eigen::Array<double, Planes, 3> &x, int lanes)
{
  const Matrix3 g = plane_sums(m, x, lanes);
  return (Vector6() << g(0, 0), g(1, 1), g(2, 2), g(0, 1) + g(1, 0), g(0, 2) + g(2, 0), g(1, 2) + g(2, 1)).finished();
}

/// Entry (a, b) of Σ_k P(m_k)ᵀ M_k P(m_k) is a sum of one to four of the moments
/// S(pq, 3i + j) = Σ_k m_p m_q (M_k)_ij, because Voigt column a of P(m) has one non-zero (normal
/// entries) or two (shear entries), P_ia = m_p. The entries are bilinear in m, so 54 sums over the
/// planes replace the three 36-entry rank-one updates per plane of the term-by-term assembly.
struct MomentSum
{
  int count = 0;
  int index[4] = {};  ///< into the column-major 6×9 moments
};

inline constexpr std::array<MomentSum, 36> make_moment_sums()
{
  // Column a of P(m): pairs (row i, component p of m) with P_ia = m_p.
  constexpr int terms[6] = {1, 1, 1, 2, 2, 2};
  constexpr int row[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  constexpr int component[6][2] = {{0, 0}, {1, 1}, {2, 2}, {1, 0}, {2, 0}, {2, 1}};
  constexpr int voigt_pair[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};  // Voigt index of (p, q)
  std::array<MomentSum, 36> sums{};
  for (int b = 0; b < 6; ++b)
    for (int a = 0; a < 6; ++a)
    {
      MomentSum &sum = sums[6 * b + a];  // column-major, as Matrix6
      for (int s = 0; s < terms[a]; ++s)
        for (int u = 0; u < terms[b]; ++u)
          sum.index[sum.count++] =
            6 * (3 * row[a][s] + row[b][u]) + voigt_pair[component[a][s]][component[b][u]];
    }
  return sums;
}

inline constexpr std::array<MomentSum, 36> moment_sums = make_moment_sums();

/// J += Σ_k P(m_k)ᵀ M_k P(m_k) from the moments (see MomentSum).
inline void add_spread_moments(Matrix6 &jacobian, const Eigen::Matrix<double, 6, 9> &moments)
{
  // Unrolled, the table folds into plain loads: the generic loop cost as much as a product.
#pragma GCC unroll 36
  for (int e = 0; e < 36; ++e)
  {
    double sum = moments.data()[moment_sums[e].index[0]];
    for (int t = 1; t < moment_sums[e].count; ++t)
      sum += moments.data()[moment_sums[e].index[t]];
    jacobian.data()[e] += sum;
  }
}
}  // namespace suffusion::material::chang_hicher
