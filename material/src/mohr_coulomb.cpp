#include "suffusion/material/mohr_coulomb.hpp"

#include "suffusion/material/law_registry.hpp"
#include "suffusion/material/linear_elastic.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <stdexcept>

namespace suffusion::material
{
namespace
{
/// Relative to the largest trial principal stress (plus c and the cut-off): returned principal
/// stresses out of order by less than this are in order, a Kuhn–Tucker condition violated by
/// less than this holds, trial eigenvalues closer than this are coincident for the spin terms.
constexpr double ordering_tolerance = 1e-12;
constexpr double kuhn_tucker_tolerance = 1e-10;
constexpr double coincidence_tolerance = 1e-9;

/// An active set of return_with_tension_cutoff is a bit per plane of planes_; these are the
/// cut-off's planes.
constexpr unsigned cutoff_plane_bits = 0b111000;

bool in_order(const Vector3 &stress, double tolerance)
{
  return stress[0] >= stress[1] - tolerance && stress[1] >= stress[2] - tolerance;
}
}  // namespace

struct MohrCoulombLaw::PrincipalReturn
{
  Vector3 stress;                 ///< returned principal stresses, tension positive, trial's order
  Matrix3 derivative;             ///< dσ / dσ^trial in principal stresses
  MohrCoulombReturn region = MohrCoulombReturn::elastic;
  bool vertex = false;            ///< the active planes fix the stress (derivative zero)
};

MohrCoulombLaw::MohrCoulombLaw(const MohrCoulombParameters &p)
    : parameters_(p), elastic_stiffness_(isotropic_elastic_tangent(p.young, p.poisson))
{
  if (!(p.cohesion >= 0) || !(p.phi_deg >= 0 && p.phi_deg < 90) || !(p.psi_deg >= 0 && p.psi_deg <= p.phi_deg) ||
      !(p.tension_cutoff >= 0) || (p.cohesion == 0 && p.phi_deg == 0))
    throw std::invalid_argument("Mohr–Coulomb parameters out of range (c >= 0, 0 <= psi <= phi < 90 degrees, "
                                "c or phi > 0, tension cut-off >= 0)");
  principal_stiffness_ = elastic_stiffness_.topLeftCorner<3, 3>();
  principal_compliance_ = principal_stiffness_.inverse();
  shear_modulus_ = elastic_stiffness_(3, 3);
  const double degree = std::acos(-1.0) / 180.0;
  const double sin_phi = std::sin(p.phi_deg * degree), cos_phi = std::cos(p.phi_deg * degree);
  sin_psi_ = std::sin(p.psi_deg * degree);
  apex_ = sin_phi > 0 ? p.cohesion * cos_phi / sin_phi : HUGE_VAL;
  // Admissible Mohr–Coulomb stresses have σ1 ≤ c cot φ: a cut-off at or above the apex never binds.
  tension_cutoff_active_ = p.tension_cutoff < apex_;

  // (σ_i − σ_j) + (σ_i + σ_j) sin φ ≤ 2 c cos φ, σ_i the more tensile; the flow has ψ for φ.
  const auto coulomb = [&](int i, int j) {
    YieldPlane plane{Vector3::Zero(), Vector3::Zero(), 2.0 * p.cohesion * cos_phi};
    plane.normal[i] = 1.0 + sin_phi;
    plane.normal[j] = -(1.0 - sin_phi);
    plane.flow[i] = 1.0 + sin_psi_;
    plane.flow[j] = -(1.0 - sin_psi_);
    return plane;
  };
  const auto rankine = [&](int i) {
    return YieldPlane{Vector3::Unit(i), Vector3::Unit(i), p.tension_cutoff};
  };
  planes_ = {coulomb(0, 2), coulomb(0, 1), coulomb(1, 2), rankine(0), rankine(1), rankine(2)};
}

std::unique_ptr<MaterialState> MohrCoulombLaw::create_state(const Vector6 &stress) const
{
  return std::make_unique<MohrCoulombState>(stress);
}

double MohrCoulombLaw::yield_function(const Vector6 &stress) const
{
  // Eigen sorts ascending; negated (tension positive) they are the book's σ1 ≥ σ2 ≥ σ3.
  const Vector3 principal = -Eigen::SelfAdjointEigenSolver<Matrix3>(stress_tensor(stress), Eigen::EigenvaluesOnly).eigenvalues();
  return planes_[0].normal.dot(principal) - planes_[0].limit;
}

bool MohrCoulombLaw::return_to_planes(const YieldPlane *const *planes, int count, const Vector3 &trial,
                                      PrincipalReturn &result, Vector3 &multipliers) const
{
  // σ = σ^trial − Σ_k Δγ_k D N_k with Φ_j(σ) = 0 for every active plane: linear in Δγ because the
  // planes are planes and D is constant, A Δγ = Φ(σ^trial) with A_jk = n_j · D N_k. The rows and
  // columns of the unused planes are the identity's, so one fixed-size solve serves 1 to 3 planes.
  Matrix3 flows = Matrix3::Zero(), normals = Matrix3::Zero(), system = Matrix3::Identity();
  Vector3 violation = Vector3::Zero();
  for (int k = 0; k < count; ++k)
  {
    flows.col(k) = principal_stiffness_ * planes[k]->flow;
    normals.col(k) = planes[k]->normal;
    violation[k] = planes[k]->normal.dot(trial) - planes[k]->limit;
  }
  for (int j = 0; j < count; ++j)
    for (int k = 0; k < count; ++k)
      system(j, k) = normals.col(j).dot(flows.col(k));
  Eigen::FullPivLU<Matrix3> lu(system);
  lu.setThreshold(1e-10);
  if (!lu.isInvertible())
    return false;
  multipliers = lu.solve(violation);
  result.stress = trial - flows * multipliers;
  result.derivative = Matrix3::Identity() - flows * lu.inverse() * normals.transpose();
  result.vertex = count == 3;
  return true;
}

void MohrCoulombLaw::return_mohr_coulomb(const Vector3 &trial, PrincipalReturn &result) const
{
  result.stress = trial;
  result.derivative.setIdentity();
  result.region = MohrCoulombReturn::elastic;
  result.vertex = false;
  const YieldPlane *active[2] = {&planes_[0], nullptr};
  if (active[0]->normal.dot(trial) - active[0]->limit <= 0)
    return;
  const double tolerance = ordering_tolerance * (trial.cwiseAbs().maxCoeff() + parameters_.cohesion);
  Vector3 multipliers;

  // Box 8.4: one-vector return to the main plane, valid if it keeps σ1 ≥ σ2 ≥ σ3.
  return_to_planes(active, 1, trial, result, multipliers);
  result.region = MohrCoulombReturn::main_plane;
  if (in_order(result.stress, tolerance))
    return;

  // Box 8.5: w = (1 − sin ψ, −2, 1 + sin ψ) is orthogonal to the main plane's return direction,
  // so w · σ^trial is that of the main-plane return, which is positive on the right edge's side.
  const bool right = (1.0 - sin_psi_) * trial[0] - 2.0 * trial[1] + (1.0 + sin_psi_) * trial[2] > 0;
  active[1] = &planes_[right ? 1 : 2];
  return_to_planes(active, 2, trial, result, multipliers);
  result.region = right ? MohrCoulombReturn::right_edge : MohrCoulombReturn::left_edge;
  // On an edge two principal stresses are equal; made exactly so, the pair's spin term is zero.
  const int first = right ? 1 : 0;
  result.stress[first] = result.stress[first + 1] = 0.5 * (result.stress[first] + result.stress[first + 1]);
  if (in_order(result.stress, tolerance))
    return;

  // The edge return passed the apex: perfectly plastic, the stress is the apex whatever ψ.
  result.stress.setConstant(apex_);
  result.derivative.setZero();
  result.region = MohrCoulombReturn::apex;
  result.vertex = true;
}

bool MohrCoulombLaw::return_with_tension_cutoff(const Vector3 &trial, PrincipalReturn &result) const
{
  // Called when the Mohr–Coulomb return leaves σ1 above the cut-off, so a cut-off plane is active.
  // Every return here is the linear solve of return_to_planes; the first active set (fewest
  // planes first) whose return satisfies the Kuhn–Tucker conditions — Δγ ≥ 0, every plane
  // Φ ≤ 0, the principal order kept — is the answer. At most 34 sets, each a 3×3 solve: this
  // runs only at points in tension.
  const double scale = trial.cwiseAbs().maxCoeff() + parameters_.cohesion + parameters_.tension_cutoff;
  const double tolerance = kuhn_tucker_tolerance * scale;
  const YieldPlane *active[3];
  PrincipalReturn candidate;
  Vector3 multipliers;
  for (std::size_t count = 1; count <= 3; ++count)
    for (unsigned set = 1; set < (1u << planes_.size()); ++set)
    {
      if (std::bitset<6>(set).count() != count || !(set & cutoff_plane_bits))
        continue;
      int n = 0;
      for (std::size_t plane = 0; plane < planes_.size(); ++plane)
        if (set & (1u << plane))
          active[n++] = &planes_[plane];
      if (!return_to_planes(active, n, trial, candidate, multipliers))
        continue;
      bool admissible = in_order(candidate.stress, tolerance);
      for (int k = 0; k < n; ++k)
        admissible = admissible && 2.0 * shear_modulus_ * multipliers[k] >= -tolerance;
      for (const YieldPlane &plane : planes_)
        admissible = admissible && plane.normal.dot(candidate.stress) - plane.limit <= tolerance;
      if (!admissible)
        continue;
      result = candidate;
      result.region = MohrCoulombReturn::tension_cutoff;
      return true;
    }
  return false;
}

Matrix6 MohrCoulombLaw::consistent_tangent(const Matrix3 &axes, const Vector3 &trial,
                                           const PrincipalReturn &result) const
{
  // Principal part: dσ_i/dε^trial_j = (dσ/dσ^trial) D.
  const Matrix3 principal_tangent = result.derivative * principal_stiffness_;
  // Spin part: a shear of the principal axes (i, j) rotates them, which changes σ by
  // (σ_i − σ_j)/(ε_i − ε_j) = 2G (σ_i − σ_j)/(σ^trial_i − σ^trial_j) times that shear. For coincident
  // trial eigenvalues the quotient is its limit dσ_i/dε_i − dσ_i/dε_j (de Souza Neto et al.,
  // Appendix A); the exact equalities set on the edges and at the apex make the quotient 0 there.
  const double coincident = coincidence_tolerance * trial.cwiseAbs().maxCoeff();
  Matrix3 spin = Matrix3::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j)
      {
        const double trial_gap = trial[i] - trial[j];
        spin(i, j) = std::abs(trial_gap) > coincident
                         ? 2.0 * shear_modulus_ * (result.stress[i] - result.stress[j]) / trial_gap
                         : principal_tangent(i, i) - principal_tangent(i, j);
      }
  // Column k: the stress rate of a unit strain rate k, through the principal axes and back.
  Matrix6 tangent;
  for (int k = 0; k < 6; ++k)
  {
    const Matrix3 strain = axes.transpose() * strain_tensor(Vector6::Unit(k)) * axes;
    Matrix3 stress = spin.cwiseProduct(strain);
    stress.diagonal() = principal_tangent * strain.diagonal();
    tangent.col(k) = stress_voigt(axes * stress * axes.transpose());
  }
  if (result.vertex)
    tangent += vertex_stiffness_fraction * elastic_stiffness_;
  return tangent;
}

IntegrationReport MohrCoulombLaw::integrate_point(const MohrCoulombState &start, const Vector6 &strain_increment,
                                                  MohrCoulombState &end, Matrix6 *tangent) const
{
  IntegrationReport report;
  const Vector6 trial = start.stress_ + elastic_stiffness_ * strain_increment;
  if (!trial.allFinite())
  {
    report.status = IntegrationStatus::failed;
    return report;
  }
  // The one sign conversion: the book is tension positive, σ_book = −σ (Eigen's ascending
  // eigenvalues, negated, are the book's σ1 ≥ σ2 ≥ σ3). Strains flip with the stresses, so the
  // tangent dσ/dε is the same in both conventions and needs no conversion.
  const Eigen::SelfAdjointEigenSolver<Matrix3> spectral(stress_tensor(trial));
  const Matrix3 &axes = spectral.eigenvectors();
  const Vector3 trial_principal = -spectral.eigenvalues();

  PrincipalReturn principal;
  return_mohr_coulomb(trial_principal, principal);
  if (tension_cutoff_active_ && principal.stress[0] > parameters_.tension_cutoff &&
      !return_with_tension_cutoff(trial_principal, principal))
  {
    report.status = IntegrationStatus::failed;
    return report;
  }
  if (principal.region == MohrCoulombReturn::elastic)
  {
    end.stress_ = trial;
    end.equivalent_plastic_strain_ = start.equivalent_plastic_strain_;
    end.plastic_strain_increment_ = 0;
    end.last_return_ = MohrCoulombReturn::elastic;
    if (tangent)
      *tangent = elastic_stiffness_;
    return report;
  }
  // The plastic strain is what the elastic strain lost: Δε^p = C (σ^trial − σ), on the trial's axes.
  const Vector3 plastic_strain = principal_compliance_ * (trial_principal - principal.stress);
  const double plastic_strain_increment = std::sqrt(2.0 / 3.0) * plastic_strain.norm();
  end.stress_ = stress_voigt(axes * (-principal.stress).asDiagonal() * axes.transpose());
  end.equivalent_plastic_strain_ = start.equivalent_plastic_strain_ + plastic_strain_increment;
  end.plastic_strain_increment_ = plastic_strain_increment;
  end.last_return_ = principal.region;
  report.tension_cutoff =
      principal.region == MohrCoulombReturn::apex || principal.region == MohrCoulombReturn::tension_cutoff;
  if (tangent)
    *tangent = consistent_tangent(axes, trial_principal, principal);
  return report;
}

BatchReport MohrCoulombLaw::integrate(const PointBatch &batch) const
{
  return integrate_batch<MohrCoulombState>(
      batch, [this](const MohrCoulombState &start, const Vector6 &increment, const double *,
                    MohrCoulombState &end, Matrix6 *tangent) {
        return integrate_point(start, increment, end, tangent);
      });
}

std::unique_ptr<MaterialLaw> MohrCoulombLaw::with_strength_reduced(double factor) const
{
  MohrCoulombParameters reduced = parameters_;
  reduced.phi_deg = reduced_angle_deg(parameters_.phi_deg, factor);
  reduced.psi_deg = std::min(reduced_angle_deg(parameters_.psi_deg, factor), reduced.phi_deg);
  reduced.cohesion = parameters_.cohesion / factor;
  return std::make_unique<MohrCoulombLaw>(reduced);
}
std::vector<std::string> MohrCoulombLaw::internal_variable_names() const
{
  return {"equivalent_plastic_strain", "plastic_strain_increment", "return_region"};
}

void MohrCoulombLaw::internal_variables(const MaterialState &state, double *values) const
{
  const MohrCoulombState &point = MohrCoulombState::of(state);
  values[0] = point.equivalent_plastic_strain_;
  values[1] = point.plastic_strain_increment_;
  values[2] = static_cast<double>(point.last_return_);
}

const CardSchema<MohrCoulombParameters> &MohrCoulombLaw::card_schema()
{
  using tools::closed;
  using P = MohrCoulombParameters;
  static const CardSchema<P> schema =
    CardSchema<P>()
      .number("young", &P::young, closed(1e3, 1e12, "Pa"), true, "Young's modulus E")
      .number("poisson", &P::poisson, tools::open(-1, 0.5), true, "Poisson's ratio ν")
      .number("cohesion", &P::cohesion, closed(0, 1e9, "Pa"), true,
              "c; 0 is allowed (a cohesionless soil), not together with φ = 0")
      .number("phi_deg", &P::phi_deg, closed(0, 89, "deg"), true, "friction angle φ")
      .number("psi_deg", &P::psi_deg, closed(0, 89, "deg"), true, "dilatancy angle ψ ≤ φ (ψ < φ: non-associated)")
      .number("tension_cutoff", &P::tension_cutoff, closed(0, 1e9, "Pa"), false,
              "tensile strength: the most tensile principal stress is limited to it")
      .check([](const P &p, const KeyReader &keys) {
        if (p.psi_deg > p.phi_deg)
          keys.fail("psi_deg", "dilatancy angle larger than the friction angle");
        if (p.cohesion == 0 && p.phi_deg == 0)
          keys.fail("phi_deg", "zero together with the cohesion: the material would have no strength");
      });
  return schema;
}

LawRegistration mohr_coulomb_registration()
{
  return make_registration<MohrCoulombLaw>("mohr-coulomb",
                                           "linear elasticity, a Mohr–Coulomb surface with non-associated flow and an "
                                           "optional tension cut-off, perfectly plastic");
}
}  // namespace suffusion::material
