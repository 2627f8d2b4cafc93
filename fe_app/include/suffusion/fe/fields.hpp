#pragma once
// The prescribed fields of a scene: the pore-water pressure u_w(x) and the eroded fraction
// fe(x, t). No flow and no transport are solved: both come from the scene, as expressions in
// x, y (, z) and t read by deal.II's FunctionParser, or from a phreatic polyline and erosion zones.

#include "suffusion/fe/scene.hpp"

#include <deal.II/base/function_parser.h>
#include <deal.II/base/point.h>

#include <memory>
#include <utility>
#include <vector>

namespace suffusion::fe
{
/// u_w = (hydrostatic part, grown with the self weight) − (suction): hydrostatic below a phreatic
/// polyline and capillary suction above it, or an expression (all hydrostatic) [Pa, compression
/// positive as the laws' stresses].
template <int dim>
class PorePressureField
{
public:
  explicit PorePressureField(const Scene &scene);
  /// The part that grows with the self weight (≥ 0 for a phreatic surface).
  double hydrostatic(const dealii::Point<dim> &point) const;
  /// The suction present from the start (≥ 0): capillary above the phreatic surface, never below
  /// the scene's minimum suction.
  double suction(const dealii::Point<dim> &point) const;
  /// Height of the phreatic surface above x (−∞ where there is none): below it the soil is
  /// saturated.
  bool saturated(const dealii::Point<dim> &point) const;
  bool active() const
  {
    return !phreatic_.empty() || expression_ != nullptr || suction_cap_ > 0 || minimum_suction_ > 0;
  }

private:
  double phreatic_height(double x) const;
  std::vector<std::pair<double, double>> phreatic_;  ///< (x, y), x increasing
  std::unique_ptr<dealii::FunctionParser<dim>> expression_;
  double water_unit_weight_, suction_cap_, minimum_suction_;
};

/// fe(x, t): an expression, or zones (a polygon, or a material id) whose fe follows a time table.
template <int dim>
class ErodedFractionField
{
public:
  explicit ErodedFractionField(const Scene &scene);
  /// fe at a point of a cell of material id `material` at time t.
  double value(const dealii::Point<dim> &point, dealii::types::material_id material, double time) const;
  bool active() const { return active_; }

private:
  bool active_ = false;
  std::unique_ptr<dealii::FunctionParser<dim>> expression_;
  std::vector<std::pair<double, double>> polygon_;  ///< the zone's outline in the x–y plane
  int material_id_ = -1;                            ///< the zone as a material id (−1: polygon)
  std::vector<double> z_range_;                     ///< 3D: the prism's z range (empty: all)
  std::vector<std::pair<double, double>> history_;  ///< (t, fe), t increasing; linear between
};

/// A table of (x, y) with x increasing, linear between its points and constant beyond its ends.
double interpolate(const std::vector<std::pair<double, double>> &table, double x);

/// Whether (x, y) lies inside a closed polygon (even–odd rule).
bool inside_polygon(const std::vector<std::pair<double, double>> &polygon, double x, double y);

/// "a, b; c, d; ..." as pairs; throws SceneError naming `entry` if malformed.
std::vector<std::pair<double, double>> parse_pairs(const std::string &text, const std::string &scene_file,
                                                   const std::string &entry);
}  // namespace suffusion::fe
