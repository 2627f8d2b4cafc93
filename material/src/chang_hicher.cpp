#include "suffusion/material/chang_hicher.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace suffusion::material
{
namespace
{
constexpr double degree = M_PI / 180.0;

/// P(m) with (σ m)_i = Σ_a P_ia σ_a for a Voigt stress, so that Pᵀ δ = sym(m ⊗ δ) with
/// engineering shears: one matrix carries the static hypothesis and its dual kinematics.
Eigen::Matrix<double, 3, 6> spread_matrix(const Vector3 &m)
{
  Eigen::Matrix<double, 3, 6> p = Eigen::Matrix<double, 3, 6>::Zero();
  p(0, 0) = m[0], p(0, 3) = m[1], p(0, 4) = m[2];
  p(1, 1) = m[1], p(1, 3) = m[0], p(1, 5) = m[2];
  p(2, 2) = m[2], p(2, 4) = m[0], p(2, 5) = m[1];
  return p;
}

const Vector6 voigt_identity = (Vector6() << 1, 1, 1, 0, 0, 0).finished();

/// de/dΔε at a step's end from its start's, the step taking `fraction` of the increment's strain:
/// ln(1+e) = ln v − ln(1−fe) and ln v moves by −fraction tr Δε (fe does not depend on the strain).
Eigen::Matrix<double, 1, 6> void_ratio_sensitivity(const Eigen::Matrix<double, 1, 6> &start, double void_ratio_start,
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
/// fast only with the number of planes fixed at compile time: over the rule's run-time count each
/// entry became a reduction of its own and cost twice as much (and the fixed-size product over
/// all 38 planes took 1.4× this block's time, measured).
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

constexpr std::array<MomentSum, 36> make_moment_sums()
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

constexpr std::array<MomentSum, 36> moment_sums = make_moment_sums();

/// J += Σ_k P(m_k)ᵀ M_k P(m_k) from the moments (see MomentSum).
void add_spread_moments(Matrix6 &jacobian, const Eigen::Matrix<double, 6, 9> &moments)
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
}  // namespace

/// Everything one evaluation of the step equations produces.
struct ChangHicherLaw::StepContext
{
  const ChangHicherState *start = nullptr;
  double void_ratio = 0;   ///< e at the end of the step (known from the strain)
  double scale = 0;        ///< c = 1/((N/V) l) at the end
  double scale_start = 0;  ///< and at the start
  Vector6 target;          ///< ε(σ_n) + Δε: what the elastic–plastic strain of σ_{n+1} must equal
  /// Weights of the end direction t and ratio r in the step's flow direction: ½ and ½ (the
  /// trapezoidal rule) for a plane sheared at the start; 1 and ½ for one pressed but unsheared
  /// (r = 0 there, no direction yet); 1 and 1 for one that carried no force at all (0/0: from
  /// zero stress the exact path is radial and r is constant along it).
  PlaneArray direction_weight, ratio_weight;
  /// The start's share of the flow direction: (1 − α_t) t_n + (tanΦ_0 − (1 − α_r) r_n) n.
  PlaneVectors flow_start;
  PlaneArray sliding_start;  ///< Δ^p_n, zero on padding planes
  /// Hertz–Mindlin only: the start's tangential forces, ∫ df_n/k_n and shear compliance 1/k_t.
  PlaneVectors shear_force_start;
  PlaneArray normal_displacement_start, shear_compliance_start;
};

struct ChangHicherLaw::Evaluation
{
  double interlocking;                ///< tan Φ_p at the trial stress
  Vector6 residual;                   ///< ε(σ) − ε_n − Δε
  Matrix6 jacobian;                   ///< ∂residual/∂σ: the algorithmic compliance
  Vector6 residual_void_ratio;        ///< ∂residual/∂e at fixed σ, for the tangent
  PlaneArray sliding;                 ///< Δ^p at the trial stress
  PlaneVectors plastic_increment;     ///< dΔ g per plane
  PlaneVectors direction;             ///< t = f_s/T at the trial stress (0 where unsheared)
  PlaneArray ratio;                   ///< r = T/f_n at the trial stress (0 where unsheared)
};


ChangHicherLaw::ChangHicherLaw(const ChangHicherParameters &parameters) : parameters_(parameters)
{
  PlaneRule rule;
  if (!make_plane_rule(parameters.planes, rule))
    throw std::invalid_argument("unknown contact-plane rule '" + parameters.planes + "'");
  if (static_cast<int>(rule.normals.size()) > max_planes)
    throw std::invalid_argument("contact-plane rule '" + parameters.planes + "' has too many planes");

  // The fabric of the rule; exactly I/3 for the Bažant–Oh rules, kept general so that the
  // static hypothesis stays exact (σ = (N l/V) Σ w f ⊗ n) for any rule.
  Matrix3 fabric = Matrix3::Zero();
  for (std::size_t a = 0; a < rule.normals.size(); ++a)
    fabric += rule.weights[a] * rule.normals[a] * rule.normals[a].transpose();
  const Matrix3 fabric_inverse = fabric.inverse();

  normal_stiffness_ = parameters.kn_over_d * parameters.branch_length;
  tangential_stiffness_ = parameters.kt_over_kn * normal_stiffness_;
  plastic_stiffness_ = parameters.kp_over_kn * normal_stiffness_;
  inverse_plastic_stiffness_ = 1.0 / plastic_stiffness_;
  hertz_mindlin_ = parameters.contact_elasticity == "hertz-mindlin";
  if (!hertz_mindlin_ && parameters.contact_elasticity != "linear")
    throw std::invalid_argument("unknown contact elasticity '" + parameters.contact_elasticity + "'");
  if (hertz_mindlin_)
  {
    if (!(parameters.grain_shear_modulus > 0) || !(parameters.hertz_exponent >= 0 && parameters.hertz_exponent < 1))
      throw std::invalid_argument("Hertz–Mindlin contacts need G_g > 0 and 0 <= n < 1");
    const double l = parameters.branch_length;
    hertz_exponent_ = parameters.hertz_exponent;
    hertz_reference_force_ = parameters.grain_shear_modulus * l * l;
    // f_n = 3 c p under an isotropic p (the Bažant–Oh fabric is I/3), with c = l²/ρ at e0.
    floor_force_ = 3 * parameters.p_floor * l * l / parameters.contact_density;
    floor_compliance_ = std::pow(hertz_reference_force_ / floor_force_, hertz_exponent_) / normal_stiffness_;
  }
  tan_phi_mu_ = std::tan(parameters.phi_mu_deg * degree);
  tan_phi_0_ = std::tan(parameters.phi_0_deg * degree);

  plane_count_ = static_cast<int>(rule.normals.size());
  lane_count_ = (plane_count_ + 1) / 2 * 2;
  elastic_compliance_unit_.setZero();
  columns_.normal.setZero();
  columns_.dual.setZero();
  columns_.weight.setZero();
  for (int k = 0; k < plane_count_; ++k)
  {
    const Vector3 &normal = rule.normals[k];
    const Vector3 dual = fabric_inverse * normal;
    const Eigen::Matrix<double, 3, 6> spread = spread_matrix(dual);
    const Matrix3 contact_compliance =
      Matrix3::Identity() / tangential_stiffness_ +
      (1.0 / normal_stiffness_ - 1.0 / tangential_stiffness_) * normal * normal.transpose();
    elastic_compliance_unit_ += rule.weights[k] * spread.transpose() * contact_compliance * spread;
    columns_.normal.row(k) = normal.transpose().array();
    columns_.dual.row(k) = dual.transpose().array();
    columns_.weight[k] = rule.weights[k];
  }
  columns_.dual_products = symmetric_products(columns_.dual, columns_.dual);
  columns_.dual_products.rightCols<3>() *= 0.5;  // m_p m_q, not the symmetric sum 2 m_p m_q
}

ChangHicherLaw::LocalForces ChangHicherLaw::local_forces(double scale, const Vector6 &stress) const
{
  const PlaneVectors &m = columns_.dual, &n = columns_.normal;
  // Filled as a local and returned as a copy: the compiler cannot tell the caller's object from
  // the law's arrays and would not vectorise the loop.
  LocalForces forces;
  const Vector6 scaled_stress = scale * stress;
  const int lanes = lane_count_;
  for (int k = 0; k < lanes; ++k)
  {
    const PlaneForce f = plane_force(scaled_stress, m(k, 0), m(k, 1), m(k, 2), n(k, 0), n(k, 1), n(k, 2));
    forces.normal[k] = f.normal, forces.shear[k] = f.shear;
    forces.shear_force(k, 0) = f.x, forces.shear_force(k, 1) = f.y, forces.shear_force(k, 2) = f.z;
  }
  return LocalForces(forces);
}

void ChangHicherLaw::hertz_mindlin_normal(const PlaneArray &normal_force, int lanes, NormalCompliance &out) const
{
  const auto f = normal_force.head(lanes);
  PlaneArray floored_force;
  auto floored = floored_force.head(lanes), compliance = out.compliance.head(lanes);
  floored = f.max(floor_force_);
  // 1/k_n = (G_g l² / f_n)^n / k_n0, through exp and log: Eigen vectorises those, not pow.
  compliance = (hertz_exponent_ * (hertz_reference_force_ / floored).log()).exp() / normal_stiffness_;
  // ∫ df/k_n: linear up to the floor force, then (f/k_n(f) − f_floor/k_n(f_floor))/(1 − n) more.
  const double floor_displacement = floor_force_ * floor_compliance_;
  out.displacement.head(lanes) = floor_displacement +
                                 (floored * compliance - floor_displacement) / (1 - hertz_exponent_) +
                                 (f - floored) * floor_compliance_;
  out.slope.head(lanes) = (f > floor_force_).cast<double>() * (-hertz_exponent_) * compliance / floored;
}

double ChangHicherLaw::isotropic_mean_stress(double mean_stress_start, double scale_start,
                                             double volume_strain, double scale_end) const
{
  // Under an isotropic p every plane carries f_n = 3 c p and tr ε^e = (3/l) ∫ df_n/k_n.
  const double l = parameters_.branch_length;
  const double force_start = 3 * scale_start * std::max(mean_stress_start, 0.0);
  double displacement_end;  // ∫ df_n/k_n at the end
  if (!hertz_mindlin_)
  {
    displacement_end = force_start / normal_stiffness_ + l * volume_strain / 3;
    return displacement_end * normal_stiffness_ / (3 * scale_end);
  }
  NormalCompliance start;  // one plane suffices: all carry the same force
  hertz_mindlin_normal(PlaneArray::Constant(force_start), 1, start);
  displacement_end = start.displacement[0] + l * volume_strain / 3;
  // Invert ∫ df/k_n = f_floor/k_floor + (F^n f^(1−n)/k_n0 − f_floor/k_floor)/(1 − n) above the floor.
  const double floor_displacement = floor_force_ * floor_compliance_;
  if (displacement_end <= floor_displacement)
    return displacement_end / floor_compliance_ / (3 * scale_end);
  const double n = hertz_exponent_;
  const double power = normal_stiffness_ / std::pow(hertz_reference_force_, n) *
                       (floor_displacement + (1 - n) * (displacement_end - floor_displacement));
  return std::pow(power, 1 / (1 - n)) / (3 * scale_end);
}

ChangHicherState ChangHicherLaw::initial_state(const Vector6 &stress, double void_ratio) const
{
  ChangHicherState state;
  state.stress = stress;
  state.void_ratio = void_ratio;
  state.eroded_fraction = 0;
  state.specific_volume = 1 + void_ratio;
  // Each plane starts on its hardening curve, as after a monotonic loading to this stress, so
  // that an anisotropic initial stress is not an instant jump of sliding in the first step. The
  // plastic displacements start at zero: only their increments enter the strain.
  const double a = interlocking_friction(void_ratio, mean_stress(stress));
  const LocalForces forces = local_forces(force_scale(void_ratio), stress);
  for (int k = 0; k < n_planes(); ++k)
  {
    state.plastic_displacement[k].setZero();
    const double shear = forces.shear[k], fn = forces.normal[k];
    const double r = fn > 0 ? shear / fn : 0.0;
    state.sliding[k] = r > 0 && r < a ? shear * a / (plastic_stiffness_ * (a - r)) : 0.0;
  }
  return state;
}

double ChangHicherLaw::force_scale(double e) const
{
  // c = 1/((N/V) l) with N/V = (N/V)_0 (1+e0) e0 / ((1+e) e) (seed Eq. 14), (N/V)_0 = ρ / l³.
  const double l = parameters_.branch_length, e0 = parameters_.e0;
  return l * l / parameters_.contact_density * (1 + e) * e / ((1 + e0) * e0);
}

double ChangHicherLaw::force_scale_log_derivative(double e) const
{
  return (1 + 2 * e) / ((1 + e) * e);
}

double ChangHicherLaw::critical_void_ratio(double mean_stress) const
{
  const double p = std::max(mean_stress, parameters_.p_floor);
  return parameters_.e_ref - parameters_.lambda * std::log10(p / parameters_.p_ref);
}

void ChangHicherLaw::interlocking(double e, double mean_stress, double &tan_phi_p,
                                  double &d_mean_stress, double &d_void_ratio) const
{
  // A critical void ratio at or below zero (p' beyond ~1e19 Pa for the seed card) has no meaning;
  // holding it at a tiny positive value keeps tan Φ_p finite and the derivatives consistent.
  const double e_c = std::max(critical_void_ratio(mean_stress), 1e-6);
  const double m = parameters_.m;
  tan_phi_p = std::pow(e_c / e, m) * tan_phi_mu_;
  d_void_ratio = -m * tan_phi_p / e;
  d_mean_stress = mean_stress > parameters_.p_floor && e_c > 1e-6
                    ? -m * tan_phi_p / e_c * parameters_.lambda / (mean_stress * std::log(10.0))
                    : 0.0;
}

double ChangHicherLaw::interlocking_friction(double e, double mean_stress) const
{
  double tan_phi_p, unused_p, unused_e;
  interlocking(e, mean_stress, tan_phi_p, unused_p, unused_e);
  return tan_phi_p;
}

Matrix6 ChangHicherLaw::elastic_tangent(const Vector6 &stress, double e) const
{
  const double c = force_scale(e), l = parameters_.branch_length;
  if (!hertz_mindlin_)
    return (c / l * elastic_compliance_unit_).inverse();
  // Σ (w c/l) Pᵀ [s_t I + (s_n − s_t) n ⊗ n] P at the stress's normal forces.
  const int lanes = lane_count_;
  const LocalForces forces = local_forces(c, stress);
  NormalCompliance normal;
  hertz_mindlin_normal(forces.normal, lanes, normal);
  const PlaneVectors &n = columns_.normal;
  Eigen::Array<double, padded_planes, 9> local_compliance;
  for (int k = 0; k < lanes; ++k)
  {
    const double scale = columns_.weight[k] * (c / l), shear_compliance = normal.compliance[k] / parameters_.kt_over_kn;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        local_compliance(k, 3 * i + j) =
          scale * ((normal.compliance[k] - shear_compliance) * n(k, i) * n(k, j) + (i == j ? shear_compliance : 0.0));
  }
  Matrix6 compliance = Matrix6::Zero();
  add_spread_moments(compliance, plane_sums(columns_.dual_products, local_compliance, lanes));
  return compliance.inverse();
}

double ChangHicherLaw::max_mobilised_ratio(const ChangHicherState &state) const
{
  return largest_plane_ratio(state.stress) / interlocking_friction(state.void_ratio, mean_stress(state.stress));
}

void ChangHicherLaw::prepare_step(const ChangHicherState &start, const Vector6 &strain_increment,
                                  double void_ratio_end, StepContext &step) const
{
  const double l = parameters_.branch_length;
  step.start = &start;
  step.void_ratio = void_ratio_end;
  step.scale = force_scale(void_ratio_end);
  step.scale_start = force_scale(start.void_ratio);
  const LocalForces forces = local_forces(step.scale_start, start.stress);
  // With linear contacts the residual compares whole elastic strains, ε^e(σ) − ε^e(σ_n); with
  // Hertz–Mindlin ones (whose shear response is hypoelastic) it sums the step's increments.
  step.target = strain_increment;
  const int lanes = lane_count_;
  if (hertz_mindlin_)
  {
    NormalCompliance normal;
    hertz_mindlin_normal(forces.normal, lanes, normal);
    step.shear_force_start.topRows(lanes) = forces.shear_force.topRows(lanes);
    step.normal_displacement_start.head(lanes) = normal.displacement.head(lanes);
    step.shear_compliance_start.head(lanes) = normal.compliance.head(lanes) / parameters_.kt_over_kn;
  }
  else
    step.target += (step.scale_start / l) * (elastic_compliance_unit_ * start.stress);
  // Round-off leaves a shear of ~1e-16 |f| on planes that carry none; its direction is noise,
  // and averaging it into the flow direction would break the symmetry of the response. The
  // normals are unit vectors, so |f|² = f_n² + T².
  const PlaneVectors &n = columns_.normal;
  const double loaded_force = 1e-12 * step.scale_start * parameters_.p_floor;
  PlaneArray direction_weight, ratio_weight;
  PlaneVectors flow_start;
  for (int k = 0; k < lanes; ++k)
  {
    const double fn = forces.normal[k], shear = forces.shear[k];
    const bool sheared = (shear * shear > 1e-24 * (fn * fn + shear * shear)) & (fn > 0);
    const bool loaded = fn > loaded_force;
    const double start_share_direction = sheared ? 0.5 : 0.0, start_share_ratio = loaded ? 0.5 : 0.0;
    direction_weight[k] = 1.0 - start_share_direction;
    ratio_weight[k] = 1.0 - start_share_ratio;
    const double ratio_start = (sheared ? shear : 0.0) / (sheared ? fn : 1.0);
    const double start_direction_share = (sheared ? 0.5 : 0.0) / (sheared ? shear : 1.0);  // (1 − α_t) / T
    const double normal_share = tan_phi_0_ - start_share_ratio * ratio_start;
    flow_start(k, 0) = start_direction_share * forces.shear_force(k, 0) + normal_share * n(k, 0);
    flow_start(k, 1) = start_direction_share * forces.shear_force(k, 1) + normal_share * n(k, 1);
    flow_start(k, 2) = start_direction_share * forces.shear_force(k, 2) + normal_share * n(k, 2);
  }
  step.direction_weight.head(lanes) = direction_weight.head(lanes);
  step.ratio_weight.head(lanes) = ratio_weight.head(lanes);
  step.flow_start.topRows(lanes) = flow_start.topRows(lanes);
  step.sliding_start.head(lanes).setZero();  // the padding plane stays zero
  for (int k = 0; k < n_planes(); ++k)
    step.sliding_start[k] = start.sliding[k];
}

bool ChangHicherLaw::evaluate(const Vector6 &stress, const StepContext &step, bool first_iteration,
                              bool want_jacobian, Evaluation &out, double residual_bound) const
{
  const double l = parameters_.branch_length;
  const double c = step.scale;
  double a, da_dp, da_de;
  interlocking(step.void_ratio, mean_stress(stress), a, da_dp, da_de);
  out.interlocking = a;
  const PlaneVectors &n = columns_.normal, &m = columns_.dual;

  // All planes in one loop over plane-wise columns, which the compiler turns into packets of
  // planes: a chain of whole-array expressions stored every intermediate to memory and spent
  // most of an update in loads and stores. The branches of the per-plane law (unsheared,
  // elastic, loading) are selects, and a masked-out plane gets finite stand-ins so that no NaN
  // reaches a sum.
  LocalForces forces;
  PlaneArray inverse_normal, inverse_shear, inverse_gap, required, increment, d_sliding, checked_ratio;
  PlaneVectors flow;
  Eigen::Array<double, padded_planes, 6> spread_flow;
  PlaneArray sliding_weights;
  // The evaluation's own results go to locals first: stores through `out` might alias the
  // law's and the step's arrays, and the compiler would not vectorise the loop.
  PlaneArray sliding, ratio;
  PlaneVectors direction, plastic_increment;
  const double friction_over_stiffness = a * inverse_plastic_stiffness_;
  const Vector6 scaled_stress = c * stress;
  const int lanes = lane_count_;
  for (int k = 0; k < lanes; ++k)
  {
    const double m0 = m(k, 0), m1 = m(k, 1), m2 = m(k, 2), n0 = n(k, 0), n1 = n(k, 1), n2 = n(k, 2);
    const PlaneForce f = plane_force(scaled_stress, m0, m1, m2, n0, n1, n2);
    const double fn = f.normal, tx = f.x, ty = f.y, tz = f.z, shear = f.shear;
    forces.normal[k] = fn;
    forces.shear[k] = shear;
    forces.shear_force(k, 0) = tx, forces.shear_force(k, 1) = ty, forces.shear_force(k, 2) = tz;
    // r = 0 on an unsheared plane: the hyperbola asks for no sliding. Reciprocals once (unsheared
    // planes divide by 1): divisions were a large share of an update.
    const bool sheared = shear > 0;
    const double inverse_fn = 1.0 / (sheared ? fn : 1.0), inverse_t = 1.0 / (sheared ? shear : 1.0);
    const double r = shear * inverse_fn;
    // No tension, and a plane can carry shear only while it is pressed: a plane with f_n ≤ 0 and
    // any shear, or f_n < 0, is outside the admissible set (its neighbours must carry its share).
    const bool inadmissible = (fn < 0) | (sheared & !(fn > 0));
    checked_ratio[k] = inadmissible ? HUGE_VAL : r;
    const double gap_inverse = 1.0 / (a - r);
    const double plane_required = shear * friction_over_stiffness * gap_inverse;  // inverse of Eq. 10
    const double plane_increment = plane_required - step.sliding_start[k];
    const double plane_d_sliding = plane_increment > 0 ? plane_increment : 0.0;  // > 0 on the loading planes
    sliding[k] = plane_increment > 0 ? plane_required : step.sliding_start[k];  // slides on only while loading
    ratio[k] = r;
    inverse_normal[k] = inverse_fn, inverse_shear[k] = inverse_t, inverse_gap[k] = gap_inverse;
    required[k] = plane_required, increment[k] = plane_increment, d_sliding[k] = plane_d_sliding;

    // Eq. 11 integrated by the trapezoidal rule over the step: the mean of the start and end
    // flow directions (second order; the hyperbola itself is exact, so only this has an error).
    const double dx = tx * inverse_t, dy = ty * inverse_t, dz = tz * inverse_t;
    direction(k, 0) = dx, direction(k, 1) = dy, direction(k, 2) = dz;
    const double rn = step.ratio_weight[k] * r, dw = step.direction_weight[k];
    const double gx = dw * dx - rn * n0 + step.flow_start(k, 0);
    const double gy = dw * dy - rn * n1 + step.flow_start(k, 1);
    const double gz = dw * dz - rn * n2 + step.flow_start(k, 2);
    flow(k, 0) = gx, flow(k, 1) = gy, flow(k, 2) = gz;
    plastic_increment(k, 0) = plane_d_sliding * gx;
    plastic_increment(k, 1) = plane_d_sliding * gy;
    plastic_increment(k, 2) = plane_d_sliding * gz;
    spread_flow(k, 0) = m0 * gx, spread_flow(k, 1) = m1 * gy, spread_flow(k, 2) = m2 * gz;
    spread_flow(k, 3) = m0 * gy + m1 * gx, spread_flow(k, 4) = m0 * gz + m2 * gx, spread_flow(k, 5) = m1 * gz + m2 * gy;
    sliding_weights[k] = columns_.weight[k] / l * plane_d_sliding;
  }
  if (!(checked_ratio.head(lanes).maxCoeff() < a))
    return false;  // a plane in tension or beyond its asymptote: it slides freely, no equilibrium
  out.sliding.head(lanes) = sliding.head(lanes);
  out.ratio.head(lanes) = ratio.head(lanes);
  out.direction.topRows(lanes) = direction.topRows(lanes);
  out.plastic_increment.topRows(lanes) = plastic_increment.topRows(lanes);
  const PlaneArray &fn = forces.normal, &shear = forces.shear, &r = ratio;

  // Elastic part: the strain (linear contacts: one precomputed matrix for all planes) or, with
  // Hertz–Mindlin contacts, its increment Σ (w/l) sym(m ⊗ u), u = s̄ Δf_t + Δ(∫ df_n/k_n) n, where
  // s̄ is the mean of the start and end shear compliances (trapezoidal, like the flow).
  Vector6 elastic_strain;
  NormalCompliance normal_compliance;
  PlaneArray shear_compliance;
  if (hertz_mindlin_)
  {
    hertz_mindlin_normal(fn, lanes, normal_compliance);
    PlaneVectors weighted_increment;  // (w/l) u
    for (int k = 0; k < lanes; ++k)
    {
      shear_compliance[k] =
        0.5 * (step.shear_compliance_start[k] + normal_compliance.compliance[k] / parameters_.kt_over_kn);
      const double normal_change = normal_compliance.displacement[k] - step.normal_displacement_start[k];
      const double weight_over_length = columns_.weight[k] / l;
      for (int i = 0; i < 3; ++i)
        weighted_increment(k, i) =
          weight_over_length *
          (shear_compliance[k] * (forces.shear_force(k, i) - step.shear_force_start(k, i)) + normal_change * n(k, i));
    }
    elastic_strain = spread_sum(m, weighted_increment, lanes);
  }
  else
    elastic_strain = (c / l) * (elastic_compliance_unit_ * stress);
  // The plastic strain Σ (w/l) dΔ sym(m ⊗ g).
  out.residual = elastic_strain + plane_sums(spread_flow, sliding_weights, lanes) - step.target;
  // A line-search trial whose residual does not decrease is rejected by the caller: its
  // Jacobian, the costly part, is never used.
  if (!want_jacobian || !(out.residual.norm() < residual_bound))
    return true;

  // dδ/df = g ⊗ ∂Δ/∂f + dΔ ∂g/∂f, with ∂g/∂f = α_t (I − n⊗n − t⊗t)/T − α_r n ⊗ ∂r/∂f; per plane
  // the 3×3 matrix M = (w c/l) dδ/df = (w c/l) g ⊗ ∂Δ/∂f − β t ⊗ t − n ⊗ (β n + γ ∂r/∂f) + β I,
  // which maps to Pᵀ M P in Voigt space. Again one loop over the planes.
  Eigen::Array<double, padded_planes, 9> local_compliance;  // M_ij in column 3i + j
  // Σ (w/l) x_k sym(m ⊗ g) for two more plane weights x: ∂Δ/∂a (how tan Φ_p(p') couples in)
  // and ∂Δ/∂e (for the tangent).
  Eigen::Array<double, padded_planes, 2> flow_weights;
  const double log_derivative = force_scale_log_derivative(step.void_ratio);
  for (int k = 0; k < lanes; ++k)
  {
    // On the first iteration a plane that sits on its hardening curve is taken as loading, so
    // that the first Newton step is a tangent predictor instead of an elastic overshoot.
    const bool on_curve = (shear[k] > 0) & (step.sliding_start[k] > 0) & (increment[k] > -1e-10 * step.sliding_start[k]);
    const double active = (increment[k] > 0) | (first_iteration & on_curve) ? 1.0 : 0.0;
    const double hyperbola_slope = inverse_plastic_stiffness_ * inverse_gap[k];  // 1/(k_p (a − r))
    const double slope_ratio = a * a * fn[k] * hyperbola_slope * inverse_gap[k];
    const double slope_normal = r[k] * a * hyperbola_slope;
    const double d_sliding_d_friction = -shear[k] * r[k] * hyperbola_slope * inverse_gap[k];
    const double n_k[3] = {n(k, 0), n(k, 1), n(k, 2)};
    const double t_k[3] = {direction(k, 0), direction(k, 1), direction(k, 2)};
    double ratio_gradient[3], d_sliding_d_force[3];  // ∂r/∂f and ∂Δ/∂f
    for (int j = 0; j < 3; ++j)
    {
      ratio_gradient[j] = (t_k[j] - r[k] * n_k[j]) * inverse_normal[k];
      d_sliding_d_force[j] = slope_ratio * ratio_gradient[j] + slope_normal * n_k[j];
    }
    const double scale = columns_.weight[k] * (c / l);
    const double beta = scale * d_sliding[k] * step.direction_weight[k] * inverse_shear[k];
    const double gamma = scale * d_sliding[k] * step.ratio_weight[k];
    for (int i = 0; i < 3; ++i)
    {
      const double scaled_flow = active * scale * flow(k, i), scaled_direction = beta * t_k[i];
      for (int j = 0; j < 3; ++j)
        local_compliance(k, 3 * i + j) = scaled_flow * d_sliding_d_force[j] - scaled_direction * t_k[j] -
                                         n_k[i] * (beta * n_k[j] + gamma * ratio_gradient[j]) + (i == j ? beta : 0.0);
    }
    const double weight_over_length = columns_.weight[k] / l;
    flow_weights(k, 0) = active * weight_over_length * d_sliding_d_friction;
    flow_weights(k, 1) = active * weight_over_length * (log_derivative * required[k] + d_sliding_d_friction * da_de);
  }
  Vector6 elastic_void_ratio_derivative;  // ∂(elastic part)/∂e at fixed σ, over d ln c/de
  if (hertz_mindlin_)
  {
    // (w c/l) ∂u/∂f = (w c/l)[s̄ I + (1/k_n − s̄) n ⊗ n + ½ d(1/k_t)/df_n Δf_t ⊗ n].
    PlaneVectors force_response;  // (w/l)(∂u/∂f) f
    for (int k = 0; k < lanes; ++k)
    {
      const double scale = columns_.weight[k] * (c / l);
      const double half_shear_slope = 0.5 * normal_compliance.slope[k] / parameters_.kt_over_kn;
      const double weight_over_length = columns_.weight[k] / l;
      for (int i = 0; i < 3; ++i)
      {
        const double shear_change = forces.shear_force(k, i) - step.shear_force_start(k, i);
        // Row i of the n-column term.
        const double elastic_partner =
          scale * ((normal_compliance.compliance[k] - shear_compliance[k]) * n(k, i) + half_shear_slope * shear_change);
        force_response(k, i) =
          weight_over_length * (shear_compliance[k] * forces.shear_force(k, i) +
                                (normal_compliance.compliance[k] * n(k, i) + half_shear_slope * shear_change) * fn[k]);
        for (int j = 0; j < 3; ++j)
          local_compliance(k, 3 * i + j) += elastic_partner * n(k, j);
        local_compliance(k, 4 * i) += scale * shear_compliance[k];
      }
    }
    out.jacobian.setZero();
    elastic_void_ratio_derivative = spread_sum(m, force_response, lanes);
  }
  else
  {
    out.jacobian = (c / l) * elastic_compliance_unit_;
    elastic_void_ratio_derivative = elastic_strain;  // linear in c
  }
  add_spread_moments(out.jacobian, plane_sums(columns_.dual_products, local_compliance, lanes));

  const Eigen::Matrix<double, 6, 2> flow_sums = plane_sums(spread_flow, flow_weights, lanes);
  out.residual_void_ratio = log_derivative * elastic_void_ratio_derivative + flow_sums.col(1);
  out.jacobian += flow_sums.col(0) * ((da_dp / 3.0) * voigt_identity).transpose();
  return true;
}

Vector6 ChangHicherLaw::flow_integration_error(const Vector6 &stress, const StepContext &step,
                                               const Evaluation &evaluation) const
{
  // The one-interval trapezoid A1 against the two-interval one A2 along the straight stress path
  // from σ_n to σ_{n+1}: the sliding at its middle is exact (closed form), the direction is
  // evaluated there, and (4/3)(A1 − A2) estimates A1's error (Richardson, second order).
  const ChangHicherState &start = *step.start;
  const double l = parameters_.branch_length;
  const Vector6 middle = 0.5 * (start.stress + stress);
  const double c_middle = 0.5 * (step.scale_start + step.scale);
  const double a_middle = interlocking_friction(0.5 * (start.void_ratio + step.void_ratio), mean_stress(middle));
  const PlaneVectors &n = columns_.normal, &m = columns_.dual;
  PlaneVectors weighted_error;  // (4/3)(w/l)(A1 − A2) per plane, zero where the plane did not slide
  const Vector6 scaled_middle = c_middle * middle;
  const int lanes = lane_count_;
  for (int k = 0; k < lanes; ++k)
  {
    // The flow direction g = t + (tanΦ_0 − r) n at the end (from the evaluation) and the middle.
    const double n_k[3] = {n(k, 0), n(k, 1), n(k, 2)};
    const PlaneForce f = plane_force(scaled_middle, m(k, 0), m(k, 1), m(k, 2), n_k[0], n_k[1], n_k[2]);
    const bool pressed = f.normal > 0, sheared = f.shear > 0;
    const double ratio_middle = (pressed ? f.shear : 0.0) / (pressed ? f.normal : 1.0);
    const double inverse_shear_middle = (sheared ? 1.0 : 0.0) / (sheared ? f.shear : 1.0);
    const double tangential_middle[3] = {f.x, f.y, f.z};
    // Only the planes that slid in the step have a flow error. The sliding at the middle is held
    // within the step's; a middle beyond the asymptote takes the end's.
    const double sliding_start = step.sliding_start[k], sliding_end = evaluation.sliding[k];
    const double d_sliding = sliding_end - sliding_start;
    const bool slid = d_sliding > 0, below_asymptote = ratio_middle < a_middle;
    const double hyperbola = f.shear * a_middle / (plastic_stiffness_ * (below_asymptote ? a_middle - ratio_middle : 1.0));
    const double held = hyperbola > sliding_start ? hyperbola : sliding_start;
    const double sliding_middle = below_asymptote & (held < sliding_end) ? held : sliding_end;
    const double first = sliding_middle - sliding_start, second = sliding_end - sliding_middle;
    const double inverse_d_sliding = 1.0 / (slid ? d_sliding : 1.0);
    const double weight = (slid ? (4.0 / 3.0) / l : 0.0) * columns_.weight[k];
    for (int i = 0; i < 3; ++i)
    {
      const double flow_end = evaluation.direction(k, i) + (tan_phi_0_ - evaluation.ratio[k]) * n_k[i];
      const double flow_middle = tangential_middle[i] * inverse_shear_middle + (tan_phi_0_ - ratio_middle) * n_k[i];
      // The start direction as the step's rule sees it (see StepContext).
      const double increment = evaluation.plastic_increment(k, i);
      const double flow_start = 2 * increment * inverse_d_sliding - flow_end;
      weighted_error(k, i) =
        weight * (increment - (0.5 * (flow_start + flow_middle) * first + 0.5 * (flow_middle + flow_end) * second));
    }
  }
  return spread_sum(m, weighted_error, lanes);
}

double ChangHicherLaw::largest_plane_ratio(const Vector6 &stress) const
{
  const LocalForces forces = local_forces(1.0, stress);
  double largest = 0;
  for (int k = 0; k < n_planes(); ++k)
  {
    const double fn = forces.normal[k], shear = forces.shear[k];
    if (fn < 0 || (shear > 0 && !(fn > 0)))
      return HUGE_VAL;
    if (shear > 0)
      largest = std::max(largest, shear / fn);
  }
  return largest;
}

bool ChangHicherLaw::relaxed_start(const ChangHicherState &start, double void_ratio_end, Vector6 &stress) const
{
  const double p = mean_stress(start.stress);
  const double ratio = largest_plane_ratio(start.stress);
  const double a_end = interlocking_friction(void_ratio_end, p);
  if (!(p > 0) || !(ratio >= a_end) || !std::isfinite(ratio))
    return false;
  // The start's own mobilisation (under this law's tan Φ_p at the start), kept below the
  // asymptote: where the law itself was reduced the start may lie beyond even that.
  const double mobilisation = std::min(ratio / interlocking_friction(start.void_ratio, p), 0.99);
  const double target = mobilisation * a_end;
  const Vector6 isotropic = p * voigt_identity, deviator = start.stress - isotropic;
  if (!(largest_plane_ratio(isotropic) < target))
    return false;
  // The largest ratio grows with the deviator's scale λ: bisection for the λ that meets the
  // target (relative width 1e-6; the Newton that follows does the rest).
  double inside = 0, outside = 1;
  while (outside - inside > 1e-6)
  {
    const double middle = 0.5 * (inside + outside);
    (largest_plane_ratio(isotropic + middle * deviator) < target ? inside : outside) = middle;
  }
  stress = isotropic + inside * deviator;
  return true;
}

bool ChangHicherLaw::solve_stress(const StepContext &context, const NewtonTolerances &tolerance, bool want_tangent,
                                  bool from_start, Vector6 &stress, Evaluation &evaluation,
                                  Eigen::PartialPivLU<Matrix6> &lu, int &iterations) const
{
  if (!evaluate(stress, context, from_start, true, evaluation))
    return false;
  // The iterate and the trial alternate between two buffers (an Evaluation is a few kB); the
  // caller's gets the converged one.
  Evaluation other;
  Evaluation *current = &evaluation, *trial = &other;
  const auto converged = [&] {
    if (current != &evaluation)
      evaluation = *current;
    return true;
  };
  constexpr int max_iterations = 30;
  const double final_correction = std::sqrt(tolerance.converged);  // its square is the tolerance
  bool chord = false;  // the current iterate has no Jacobian: its correction uses the last factors
  // Where planes sit at neutral loading the iterates can alternate between two sets of loading
  // planes with a residual that no longer falls; such a step needs sub-steps, and the iterations
  // left to the cap would be wasted. Give up after `stall_limit` iterations without a residual
  // below `stall_fraction` of the smallest so far.
  constexpr int stall_limit = 5;
  constexpr double stall_fraction = 0.9;
  double smallest_residual = current->residual.norm();
  int stalled = 0;
  for (iterations = 1; iterations <= max_iterations; ++iterations)
  {
    if (!chord)
      lu.compute(current->jacobian);
    const Vector6 correction = -lu.solve(current->residual);
    if (!correction.allFinite())
      return false;
    const double size = correction.cwiseAbs().maxCoeff() / std::max(stress.cwiseAbs().maxCoeff(), parameters_.p_floor);
    // A chord correction converges linearly and its iterate has no Jacobian for the tangent:
    // it never ends the iteration.
    if (size <= tolerance.converged && !chord)
      return converged();
    if (size <= final_correction && !chord)
    {
      // Newton converges quadratically: after a correction this small the error is of its
      // square, far below the tolerance. Apply it and refresh the state, unless the correction
      // is tiny (`keep_iterate`, 1e-8 of the stress at the default tolerance): then the
      // iterate's per-plane history and Jacobian are kept. They differ from those at the
      // corrected stress by the correction times the compliance's sensitivity (∝ 1/(a − r),
      // ~1e2 at the mobilisations the tests reach): ≲ 1e-6 of the tangent, a tenth of what
      // the tests allow (measured: the finite-difference comparisons moved by < 1e-8), and
      // 2e-8 of the largest sliding. A step of the usual size (a strain increment of 1e-5)
      // ends this way and saves a third evaluation. Above it, a tangent needs the Jacobian at
      // the corrected stress: near an asymptote (compliance ∝ 1/(a − r)²) the iterate's errs
      // by 3e-5 (measured).
      if (size <= tolerance.keep_iterate)
      {
        stress += correction;
        return converged();
      }
      if (evaluate(stress + correction, context, false, want_tangent, *trial))
      {
        stress += correction;
        if (want_tangent)
          lu.compute(trial->jacobian);
        else  // the previous iterate's factors and e-coupling serve the error estimate
          trial->residual_void_ratio = current->residual_void_ratio;
        current = trial;
        return converged();
      }
    }
    // Backtrack to stay inside the admissible set (every plane below its asymptote) and to make
    // the residual decrease. When the full step is admissible but overshoots (the compliance
    // grows towards the asymptotes, so a tangent step from the start goes too far), the step
    // that minimises the residual interpolated linearly along the correction is tried next.
    //
    // The next correction will be about 4 size² (quadratic convergence; 1.5–4.6 size² measured).
    // Where that is above `keep_iterate` the iterate after it needs a Jacobian of its own for
    // the tangent anyway, so the trial's would serve one correction only: a chord correction
    // with the current factors does nearly as well (it contracts by ~size × the compliance's
    // sensitivity, ~1e-2 at 1e-4) and the trial skips its Jacobian. Above 2e-4 the chord would
    // contract too little to finish in the same number of evaluations.
    const bool chord_next = !chord && 4 * size * size > tolerance.keep_iterate && size <= 2e-4;
    chord = false;
    const double residual_norm = current->residual.norm();
    double step = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 30; ++halving)
    {
      const double bound = halving >= 6 ? HUGE_VAL : (1 - 1e-4 * step) * residual_norm;
      const bool full_step = halving == 0;
      const bool admissible =
        evaluate(stress + step * correction, context, false, !(chord_next && full_step), *trial, bound);
      if (admissible && trial->residual.norm() < bound)
      {
        accepted = true;
        chord = chord_next && full_step;
        break;
      }
      const Vector6 change = admissible ? Vector6(trial->residual - current->residual) : Vector6::Zero();
      if (halving == 0 && change.squaredNorm() > 0)
        step = std::clamp(-current->residual.dot(change) / change.squaredNorm(), 0.1, 0.9);
      else
        step *= 0.5;
    }
    if (!accepted)
      return false;
    stress += step * correction;
    std::swap(current, trial);
    const double residual_now = current->residual.norm();
    if (residual_now < stall_fraction * smallest_residual)
      smallest_residual = residual_now, stalled = 0;
    else if (++stalled >= stall_limit)
      return false;
  }
  return false;
}

IntegrationReport ChangHicherLaw::integrate(const ChangHicherState &start,
                                            const Vector6 &strain_increment,
                                            double eroded_fraction_end, ChangHicherState &end,
                                            Matrix6 *tangent,
                                            const IntegrationOptions &options) const
{
  return integrate_step(start, strain_increment, eroded_fraction_end, end, tangent, options, nullptr);
}

IntegrationReport ChangHicherLaw::integrate_step(const ChangHicherState &start, const Vector6 &strain_increment,
                                                 double eroded_fraction_end, ChangHicherState &end, Matrix6 *tangent,
                                                 const IntegrationOptions &options, const SubstepChain *chain) const
{
  IntegrationReport report;
  const double tolerance = options.tolerance > 0 ? options.tolerance : parameters_.tolerance;
  if (!strain_increment.allFinite() || !(eroded_fraction_end >= 0 && eroded_fraction_end < 1))
  {
    report.status = IntegrationStatus::failed;
    return report;
  }

  // The end void ratio follows from the strain and fe alone (exact solid-volume bookkeeping).
  const double specific_volume = start.specific_volume * std::exp(-volumetric_strain(strain_increment));
  const double e = specific_volume / (1 - eroded_fraction_end) - 1;
  if (!(e > 1e-3))
  {
    // A strain that closes every void is far outside the range of the law: shrink the step.
    report.status = IntegrationStatus::needs_smaller_step;
    report.suggested_step_factor = 0.25;
    return report;
  }
  StepContext context;
  prepare_step(start, strain_increment, e, context);
  // Newton solves the stress far below the step's tolerance (the tangent is that of the
  // solved equations); the iterate's history is kept after a last correction below a
  // hundredth of the tolerance (at most 1e-8), so that it adds ~1 % to the step's error.
  const NewtonTolerances newton_tolerance{std::min(1e-10, 1e-3 * tolerance), std::min(1e-8, 1e-2 * tolerance)};

  Evaluation evaluation;
  Vector6 stress;
  Eigen::PartialPivLU<Matrix6> lu;
  bool converged = false;
  if (!start.tangent.isZero(0))
  {
    // The last step's tangent predicts this one; where its prediction is inadmissible or Newton
    // does not converge from it (a reversal towards a plane's asymptote), the start stress is
    // the safer guess.
    stress = start.stress + start.tangent * strain_increment;
    converged = solve_stress(context, newton_tolerance, tangent != nullptr, false, stress, evaluation, lu,
                             report.newton_iterations);
  }
  if (!converged)
  {
    stress = start.stress;
    int more = 0;
    converged = solve_stress(context, newton_tolerance, tangent != nullptr, true, stress, evaluation, lu, more);
    report.newton_iterations += more;
  }
  const double volume_strain = volumetric_strain(strain_increment);
  const double start_mean = mean_stress(start.stress);
  // The end mean stress of an isotropic elastic response to the step's volume strain.
  const double isotropic_end =
    converged ? 0.0 : isotropic_mean_stress(start_mean, context.scale_start, volume_strain, context.scale);
  if (!converged && volume_strain > 0)
  {
    // From (near) zero stress every point of the ray towards an inadmissible elastic trial is
    // inadmissible too (the law is homogeneous in σ), so the line search cannot help. An
    // isotropic compression of the start is admissible and a better start for Newton.
    stress = start.stress + (isotropic_end - start_mean) * voigt_identity;
    int more = 0;
    converged = solve_stress(context, newton_tolerance, tangent != nullptr, true, stress, evaluation, lu, more);
    report.newton_iterations += more;
  }

  if (!converged && isotropic_end > parameters_.p_floor && relaxed_start(start, e, stress))
  {
    int more = 0;
    converged = solve_stress(context, newton_tolerance, tangent != nullptr, true, stress, evaluation, lu, more);
    report.newton_iterations += more;
  }

  if (!converged)
  {
    // An increment that pulls the grains apart, or shears them without the confinement to carry
    // it: the elastic estimate of the end mean stress (the isotropic response of the contacts)
    // falls to the floor p_floor or below. This is the surface of a slope or a crest, where a
    // cohesionless soil opens instead of carrying tension or shear at zero confinement.
    if (isotropic_end <= parameters_.p_floor)
    {
      end = start;
      end.stress.setZero();
      end.tangent.setZero();
      end.error_coefficient = 0;
      end.void_ratio = e;
      end.eroded_fraction = eroded_fraction_end;
      end.specific_volume = specific_volume;
      if (tangent)
        *tangent = 1e-3 * elastic_tangent(Vector6::Zero(), e);
      if (chain)
      {
        // The opened point's stress no longer depends on the strain; its history is kept.
        chain->end->stress.setZero();
        chain->end->sliding = chain->start->sliding;
        chain->end->void_ratio = void_ratio_sensitivity(chain->start->void_ratio, start.void_ratio, e, chain->fraction);
      }
      report.tension_cutoff = true;
      return report;
    }
    report.status = IntegrationStatus::needs_smaller_step;
    report.suggested_step_factor = 0.25;
    return report;
  }

  // Error control on the integration of the flow direction.
  const Vector6 error_stress = lu.solve(flow_integration_error(stress, context, evaluation));
  report.error_estimate = error_stress.cwiseAbs().maxCoeff() /
                          std::max(stress.cwiseAbs().maxCoeff(), parameters_.p_floor);
  if (report.error_estimate > tolerance)
  {
    report.status = IntegrationStatus::needs_smaller_step;
    report.suggested_step_factor = std::clamp(0.9 * std::cbrt(tolerance / report.error_estimate), 0.1, 0.9);
    return report;
  }

  end.stress = stress;
  end.void_ratio = e;
  end.eroded_fraction = eroded_fraction_end;
  end.specific_volume = specific_volume;
  const double strain_size = strain_increment.norm();
  end.error_coefficient = strain_size > 0 ? report.error_estimate / (strain_size * strain_size * strain_size) : 0.0;
  const int n = n_planes();
  for (int k = 0; k < n; ++k)
  {
    end.sliding[k] = evaluation.sliding[k];
    end.plastic_displacement[k] = start.plastic_displacement[k] + evaluation.plastic_increment.row(k).transpose().matrix();
  }
  // dσ/dε = J⁻¹ (I + (1+e) ∂R/∂e ⊗ 1): the strain moves e as well as the residual. Solved by
  // columns: Eigen's solve with a matrix right-hand side takes a generic blocked path that costs
  // five times as much for a 6×6.
  for (int column = 0; column < 6; ++column)
  {
    Vector6 right_hand_side = (1 + e) * (column < 3 ? 1.0 : 0.0) * evaluation.residual_void_ratio;
    right_hand_side[column] += 1;
    end.tangent.col(column) = lu.solve(right_hand_side);
  }
  if (tangent)
    *tangent = end.tangent;
  if (chain && tangent)
    propagate_sensitivity(context, evaluation, lu, stress, *chain);
  return report;
}

void ChangHicherLaw::propagate_sensitivity(const StepContext &step, const Evaluation &evaluation,
                                           const Eigen::PartialPivLU<Matrix6> &lu, const Vector6 &stress,
                                           const SubstepChain &chain) const
{
  const IncrementSensitivity &start = *chain.start;
  IncrementSensitivity &end = *chain.end;
  const double fraction = chain.fraction;
  // J dσ + ∂R/∂e de + ∂R/∂σ_n dσ_n + ∂R/∂Δ_n dΔ_n + ∂R/∂e_n de_n = fraction dΔε, and on the
  // planes that slid in the step Δ = Δ(σ, e) of the hyperbola; the others keep Δ_n.
  const ChangHicherState &state = *step.start;
  const double l = parameters_.branch_length, c = step.scale, c_start = step.scale_start;
  const int lanes = lane_count_;
  const PlaneVectors &n = columns_.normal, &m = columns_.dual;
  end.void_ratio = void_ratio_sensitivity(start.void_ratio, state.void_ratio, step.void_ratio, fraction);
  Matrix6 right_hand_side = -evaluation.residual_void_ratio * end.void_ratio;
  right_hand_side.diagonal().array() += fraction;

  // The end's forces serve the Hertz–Mindlin start terms and the planes' sensitivity, which the
  // last sub-step skips.
  const LocalForces end_forces = hertz_mindlin_ || chain.sliding_needed ? local_forces(c, stress) : LocalForces{};
  // The start's terms; none on an increment's first sub-step, whose start does not move.
  if (chain.start_moves)
  {
    const LocalForces start_forces = local_forces(c_start, state.stress);
    NormalCompliance start_normal, end_normal;
    if (hertz_mindlin_)
    {
      hertz_mindlin_normal(start_forces.normal, lanes, start_normal);
      hertz_mindlin_normal(end_forces.normal, lanes, end_normal);
    }
    Eigen::Array<double, padded_planes, 9> start_compliance;  // (w c_n/l) ∂δ/∂f_n, M_ij in column 3i + j
    PlaneVectors start_scale_response;                         // (w/l) (∂δ/∂f_n) f_n (Hertz–Mindlin)
    PlaneVectors sliding_start_flow = PlaneVectors::Zero();    // −(w/l) g on the planes that slid
    start_compliance.topRows(lanes).setZero();
    for (int k = 0; k < lanes; ++k)
    {
      const double d_sliding = evaluation.sliding[k] - step.sliding_start[k];  // > 0 where it slid
      if (!(d_sliding > 0) && !hertz_mindlin_)
        continue;  // neither g nor its start share enters the residual: no start term
      const double n_k[3] = {n(k, 0), n(k, 1), n(k, 2)};
      const double weight_over_length = columns_.weight[k] / l;
      // The step's flow direction g, as in evaluate: only dΔ = Δ(σ, e) − Δ_n sees Δ_n.
      for (int i = 0; i < 3; ++i)
        sliding_start_flow(k, i) = (d_sliding > 0 ? -weight_over_length : 0.0) *
                                   (step.direction_weight[k] * evaluation.direction(k, i) -
                                    step.ratio_weight[k] * evaluation.ratio[k] * n_k[i] + step.flow_start(k, i));
      // The start's share of g, (1 − α_t) t_n − (1 − α_r) r_n n, moves with the start force as
      // ∂t/∂f = (I − n⊗n − t⊗t)/T and ∂r/∂f = (t − r n)/f_n; it is of degree zero in f_n, so
      // the start's force scale c_n does not move it.
      const double normal_force = start_forces.normal[k], shear = start_forces.shear[k];
      const bool sheared =
        (shear * shear > 1e-24 * (normal_force * normal_force + shear * shear)) & (normal_force > 0);
      const double inverse_shear = 1.0 / (sheared ? shear : 1.0), inverse_normal = 1.0 / (sheared ? normal_force : 1.0);
      const double ratio = shear * inverse_normal;
      const double t_n[3] = {start_forces.shear_force(k, 0) * inverse_shear,
                             start_forces.shear_force(k, 1) * inverse_shear,
                             start_forces.shear_force(k, 2) * inverse_shear};
      const double scale = columns_.weight[k] * c_start / l;
      const double beta = sheared ? scale * d_sliding * (1 - step.direction_weight[k]) * inverse_shear : 0.0;
      const double gamma = sheared ? scale * d_sliding * (1 - step.ratio_weight[k]) * inverse_normal : 0.0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          start_compliance(k, 3 * i + j) = beta * ((i == j ? 1.0 : 0.0) - n_k[i] * n_k[j] - t_n[i] * t_n[j]) -
                                           gamma * n_k[i] * (t_n[j] - ratio * n_k[j]);
      if (hertz_mindlin_)
      {
        // The elastic increment s̄ (f_t − f_t,n) + (∫df_n/k_n − its start) n, s̄ the mean of the start
        // and end shear compliances: ∂/∂f_n = ½ d(1/k_t)/df_n (f_t − f_t,n) ⊗ n − s̄ (I − n⊗n) − n⊗n/k_n.
        const double half_shear_slope = 0.5 * start_normal.slope[k] / parameters_.kt_over_kn;
        const double mean_shear =
          0.5 * (step.shear_compliance_start[k] + end_normal.compliance[k] / parameters_.kt_over_kn);
        for (int i = 0; i < 3; ++i)
        {
          const double shear_change = end_forces.shear_force(k, i) - start_forces.shear_force(k, i);
          for (int j = 0; j < 3; ++j)
            start_compliance(k, 3 * i + j) +=
              scale * (half_shear_slope * shear_change * n_k[j] -
                       mean_shear * ((i == j ? 1.0 : 0.0) - n_k[i] * n_k[j]) - start_normal.compliance[k] * n_k[i] * n_k[j]);
          start_scale_response(k, i) =
            weight_over_length * (half_shear_slope * shear_change * normal_force - mean_shear * start_forces.shear_force(k, i) -
                                  start_normal.compliance[k] * normal_force * n_k[i]);
        }
      }
    }
    Matrix6 start_jacobian = hertz_mindlin_ ? Matrix6::Zero() : Matrix6(-(c_start / l) * elastic_compliance_unit_);
    add_spread_moments(start_jacobian, plane_sums(columns_.dual_products, start_compliance, lanes));
    // The start's c_n scales its forces: the target's elastic strain (linear contacts) or the
    // start terms of the elastic increment (Hertz–Mindlin).
    const Vector6 start_void_ratio_response =
      force_scale_log_derivative(state.void_ratio) *
      (hertz_mindlin_ ? spread_sum(m, start_scale_response, lanes)
                      : Vector6(-(c_start / l) * (elastic_compliance_unit_ * state.stress)));
    right_hand_side -= start_jacobian * start.stress +
                       plane_sums(Eigen::Array<double, padded_planes, 6>(symmetric_products(m, sliding_start_flow)),
                                  start.sliding, lanes) +
                       start_void_ratio_response * start.void_ratio;
  }
  for (int column = 0; column < 6; ++column)
    end.stress.col(column) = lu.solve(right_hand_side.col(column));
  if (!chain.sliding_needed)
    return;

  // On a plane that slid, Δ = T tanΦ_p / (k_p (tanΦ_p − r)) at the end (see evaluate), and
  // dΔ = c Pᵀ∂Δ/∂f dσ + ∂Δ/∂tanΦ_p (∂tanΦ_p/∂p' dp' + ∂tanΦ_p/∂e de) + ∂Δ/∂c dc.
  double a, da_dp, da_de;
  interlocking(step.void_ratio, mean_stress(stress), a, da_dp, da_de);
  const double log_derivative = force_scale_log_derivative(step.void_ratio);
  const Eigen::Matrix<double, 1, 6> mean_stress_row = end.stress.topRows<3>().colwise().sum() / 3.0;
  end.sliding = start.sliding;
  for (int k = 0; k < lanes; ++k)
  {
    if (!(evaluation.sliding[k] > step.sliding_start[k]))
      continue;
    const double normal_force = end_forces.normal[k], shear = end_forces.shear[k], r = evaluation.ratio[k];
    const double gap_inverse = 1.0 / (a - r), hyperbola_slope = inverse_plastic_stiffness_ * gap_inverse;
    const double slope_ratio = a * a * normal_force * hyperbola_slope * gap_inverse;
    const double slope_normal = r * a * hyperbola_slope;
    const double d_friction = -shear * r * hyperbola_slope * gap_inverse;
    double g[3];  // c ∂Δ/∂f
    for (int j = 0; j < 3; ++j)
      g[j] = c * (slope_ratio * (evaluation.direction(k, j) - r * n(k, j)) / normal_force + slope_normal * n(k, j));
    // c Pᵀ ∂Δ/∂f = sym(m ⊗ c ∂Δ/∂f) with engineering shears.
    const Eigen::Matrix<double, 1, 6> stress_gradient{m(k, 0) * g[0], m(k, 1) * g[1], m(k, 2) * g[2],
                                                      m(k, 0) * g[1] + m(k, 1) * g[0], m(k, 0) * g[2] + m(k, 2) * g[0],
                                                      m(k, 1) * g[2] + m(k, 2) * g[1]};
    end.sliding.row(k) = (stress_gradient * end.stress + d_friction * da_dp * mean_stress_row +
                          (log_derivative * evaluation.sliding[k] + d_friction * da_de) * end.void_ratio)
                           .array();
  }
}

IntegrationReport ChangHicherLaw::integrate_forward_euler(const ChangHicherState &start,
                                                          const Vector6 &strain_increment,
                                                          double eroded_fraction_end, int substeps,
                                                          ChangHicherState &end) const
{
  IntegrationReport report;
  ChangHicherState current = start;
  const Vector6 increment = strain_increment / substeps;
  StepContext context;
  Evaluation evaluation;
  for (int k = 0; k < substeps; ++k)
  {
    const double fe = start.eroded_fraction + (eroded_fraction_end - start.eroded_fraction) * (k + 1) / substeps;
    const double specific_volume = current.specific_volume * std::exp(-volumetric_strain(increment));
    const double e = specific_volume / (1 - fe) - 1;
    // The continuum tangent at the start of the sub-step, at its own void ratio (planes on their
    // curve taken as loading).
    prepare_step(current, Vector6::Zero(), current.void_ratio, context);
    if (!evaluate(current.stress, context, true, true, evaluation))
    {
      report.status = IntegrationStatus::failed;
      return report;
    }
    Eigen::PartialPivLU<Matrix6> lu;
    lu.compute(evaluation.jacobian);
    const Vector6 stress = current.stress +
                           lu.solve(Matrix6::Identity() + (1 + current.void_ratio) * evaluation.residual_void_ratio *
                                                            voigt_identity.transpose()) * increment;
    // The history follows the explicit stress (the sliding is a function of it).
    prepare_step(current, increment, e, context);
    if (!evaluate(stress, context, false, false, evaluation))
    {
      report.status = IntegrationStatus::failed;
      return report;
    }
    current.stress = stress;
    current.void_ratio = e;
    current.eroded_fraction = fe;
    current.specific_volume = specific_volume;
    for (int p = 0; p < n_planes(); ++p)
    {
      current.sliding[p] = evaluation.sliding[p];
      current.plastic_displacement[p] += evaluation.plastic_increment.row(p).transpose().matrix();
    }
  }
  report.substeps = substeps;
  end = current;
  end.tangent.setZero();  // the continuum tangents of the sub-steps are not kept
  end.error_coefficient = 0;
  return report;
}

IntegrationReport ChangHicherLaw::integrate_substepped(const ChangHicherState &start,
                                                       const Vector6 &strain_increment,
                                                       double eroded_fraction_end,
                                                       ChangHicherState &end, Matrix6 *tangent,
                                                       const IntegrationOptions &options) const
{
  const double tolerance = options.tolerance > 0 ? options.tolerance : parameters_.tolerance;
  const double smallest = 1.0 / std::max(options.max_substeps, 1);
  IntegrationReport total;
  total.substeps = 0;
  double done = 0, fraction = 1;
  // The last step's error coefficient predicts this increment's error. Where it exceeds the
  // tolerance the sub-steps start at once, at the size the prediction asks for but not below a
  // tenth (the coefficient is the last step's, and the adaptive loop refines from there).
  const double strain_size = strain_increment.norm();
  const double predicted_error = start.error_coefficient * strain_size * strain_size * strain_size;
  if (predicted_error > tolerance)
    fraction = std::clamp(0.9 * std::sqrt(tolerance / predicted_error), std::max(0.1, smallest), 1.0);
  else
  {
    // Most increments need no sub-step: the whole one is tried straight into `end`, which
    // spares the copies of the state (2 kB) that sub-stepping needs.
    const IntegrationReport whole = integrate(start, strain_increment, eroded_fraction_end, end, tangent, options);
    if (whole.status != IntegrationStatus::needs_smaller_step)
    {
      IntegrationReport report = whole;
      report.substeps = whole.status == IntegrationStatus::ok ? 1 : 0;
      return report;
    }
    total.newton_iterations = whole.newton_iterations;
    fraction = whole.suggested_step_factor;
    if (fraction < smallest)
    {
      total.status = IntegrationStatus::failed;
      return total;
    }
  }
  ChangHicherState current = start, next;
  // With a tangent asked for, the chain rule runs through the sub-steps, from the current
  // state's sensitivity to Δε to the next's.
  IncrementSensitivity sensitivity[2];
  IncrementSensitivity *current_sensitivity = &sensitivity[0], *next_sensitivity = &sensitivity[1];
  bool opened_last = false;  // the last sub-step opened the point: its tangent is the opened one
  bool after_refusal = false;  // the last attempt was refused: the next accepted one does not grow
  while (done < 1)
  {
    fraction = std::min(fraction, 1 - done);
    const double fe = start.eroded_fraction +
                      (eroded_fraction_end - start.eroded_fraction) * (done + fraction == 1 ? 1 : done + fraction);
    // Error per unit step: each sub-step may err by its share of the tolerance, so that the
    // errors of many sub-steps add up to the tolerance, not to a multiple of it.
    IntegrationOptions share = options;
    share.tolerance = tolerance * fraction;
    const bool last = done + fraction >= 1 - 1e-14;
    const SubstepChain chain{fraction, done > 0, !last, current_sensitivity, next_sensitivity};
    const IntegrationReport step =
      integrate_step(current, fraction * strain_increment, fe, next, tangent, share, tangent ? &chain : nullptr);
    total.newton_iterations += step.newton_iterations;
    if (step.status == IntegrationStatus::ok)
    {
      current = next;
      std::swap(current_sensitivity, next_sensitivity);
      opened_last = step.tension_cutoff;
      done = last ? 1 : done + fraction;
      ++total.substeps;
      total.error_estimate = step.error_estimate;
      total.tension_cutoff = total.tension_cutoff || step.tension_cutoff;
      // Local error ∝ h³ against an allowance ∝ h: the step scales with the square root. Right
      // after a refusal it does not grow (Sloan et al. 2001): where the local Newton cycles the
      // size that converges is barely below the one refused, and a refusal costs the iterations
      // of several accepted sub-steps.
      const double grow = step.error_estimate > 0 ? 0.9 * std::sqrt(share.tolerance / step.error_estimate) : 2.0;
      fraction *= std::clamp(grow, 0.2, after_refusal ? 1.0 : 2.0);
      after_refusal = false;
      continue;
    }
    if (step.status == IntegrationStatus::failed)
    {
      total.status = IntegrationStatus::failed;
      return total;
    }
    fraction *= step.suggested_step_factor;
    after_refusal = true;
    if (fraction < smallest)
    {
      total.status = IntegrationStatus::failed;
      return total;
    }
  }
  end = current;
  if (tangent && !opened_last)
  {
    *tangent = current_sensitivity->stress;
    end.tangent = current_sensitivity->stress;  // the whole increment's, the better predictor of the next
  }
  return total;
}
}  // namespace suffusion::material
