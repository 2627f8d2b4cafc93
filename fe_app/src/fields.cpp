#include "suffusion/fe/fields.hpp"

#include <deal.II/base/exceptions.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

namespace suffusion::fe
{
std::vector<std::pair<double, double>> parse_pairs(const std::string &text, const std::string &scene_file,
                                                   const std::string &entry)
{
  std::vector<std::pair<double, double>> pairs;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ';'))
  {
    if (item.find_first_not_of(" \t") == std::string::npos)
      continue;
    std::stringstream values(item);
    double a = 0, b = 0;
    char comma = 0;
    std::string rest;
    if (!(values >> a >> comma >> b) || comma != ',' || (values >> rest) || !std::isfinite(a) || !std::isfinite(b))
      throw SceneError(scene_file + ": " + entry + ": '" + item + "' is not a pair 'a, b'");
    pairs.emplace_back(a, b);
  }
  return pairs;
}

double interpolate(const std::vector<std::pair<double, double>> &table, double x)
{
  if (x <= table.front().first)
    return table.front().second;
  for (std::size_t i = 1; i < table.size(); ++i)
    if (x <= table[i].first)
    {
      const auto [x0, y0] = table[i - 1];
      const auto [x1, y1] = table[i];
      return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
    }
  return table.back().second;
}

bool inside_polygon(const std::vector<std::pair<double, double>> &polygon, double x, double y)
{
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++)
  {
    const auto [xi, yi] = polygon[i];
    const auto [xj, yj] = polygon[j];
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi)
      inside = !inside;
  }
  return inside;
}

namespace
{
/// An expression of a scene, parsed and evaluated once so that a bad one is refused at once.
template <int dim>
std::unique_ptr<dealii::FunctionParser<dim>> parse_expression(const std::string &expression, bool time_dependent,
                                                              const std::string &scene_file,
                                                              const std::string &entry)
{
  const std::string variables = std::string(dim == 2 ? "x,y" : "x,y,z") + (time_dependent ? ",t" : "");
  auto function = std::make_unique<dealii::FunctionParser<dim>>(1);
  // muparser's diagnosis goes to std::cerr as several lines: it is caught here and folded into
  // the one-line message.
  std::ostringstream diagnosis;
  std::streambuf *const standard_error = std::cerr.rdbuf(diagnosis.rdbuf());
  try
  {
    function->initialize(variables, expression, {{"pi", M_PI}}, time_dependent);
    const double value = function->value(dealii::Point<dim>());
    std::cerr.rdbuf(standard_error);
    if (!std::isfinite(value))
      throw SceneError(scene_file + ": " + entry + ": '" + expression + "' is not finite at the origin");
  }
  catch (const dealii::ExceptionBase &)
  {
    std::cerr.rdbuf(standard_error);
    std::string reason;
    std::istringstream lines(diagnosis.str());
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("Message:", 0) == 0)
        reason = line.substr(line.find('<') + 1, line.rfind('>') - line.find('<') - 1);
    throw SceneError(scene_file + ": " + entry + ": cannot parse '" + expression + "'" +
                     (reason.empty() ? "" : " (" + reason + ")") + "; the variables are " + variables);
  }
  catch (...)
  {
    std::cerr.rdbuf(standard_error);
    throw;
  }
  return function;
}
}  // namespace

template <int dim>
PorePressureField<dim>::PorePressureField(const Scene &scene)
  : water_unit_weight_(scene.pore_pressure.water_unit_weight)
  , suction_cap_(scene.pore_pressure.suction_cap)
  , minimum_suction_(scene.pore_pressure.minimum_suction)
{
  const PorePressureParameters &parameters = scene.pore_pressure;
  if (!parameters.phreatic_surface.empty())
  {
    phreatic_ = parse_pairs(parameters.phreatic_surface, scene.file, "Pore pressure/Phreatic surface");
    if (phreatic_.empty())
      throw SceneError(scene.file + ": Pore pressure/Phreatic surface: no point given");
    for (std::size_t i = 1; i < phreatic_.size(); ++i)
      if (!(phreatic_[i].first > phreatic_[i - 1].first))
        throw SceneError(scene.file + ": Pore pressure/Phreatic surface: x must increase along the polyline");
  }
  else if (!parameters.expression.empty())
    expression_ = parse_expression<dim>(parameters.expression, false, scene.file, "Pore pressure/Expression");
}

template <int dim>
double PorePressureField<dim>::phreatic_height(double x) const
{
  return interpolate(phreatic_, x);
}

template <int dim>
double PorePressureField<dim>::hydrostatic(const dealii::Point<dim> &point) const
{
  if (expression_)
    return expression_->value(point);
  if (phreatic_.empty())
    return 0.0;
  return std::max(0.0, water_unit_weight_ * (phreatic_height(point[0]) - point[1]));
}

template <int dim>
double PorePressureField<dim>::suction(const dealii::Point<dim> &point) const
{
  if (expression_ || suction_cap_ <= 0)
    return minimum_suction_;
  if (phreatic_.empty())
    return std::max(suction_cap_, minimum_suction_);
  const double capillary = std::clamp(water_unit_weight_ * (point[1] - phreatic_height(point[0])), 0.0, suction_cap_);
  return std::max(capillary, minimum_suction_);
}

template <int dim>
bool PorePressureField<dim>::saturated(const dealii::Point<dim> &point) const
{
  if (expression_)
    return expression_->value(point) > 0;
  return !phreatic_.empty() && point[1] < phreatic_height(point[0]);
}

template <int dim>
ErodedFractionField<dim>::ErodedFractionField(const Scene &scene)
{
  const ErosionParameters &parameters = scene.erosion;
  if (!parameters.enabled)
    return;
  active_ = true;
  if (!parameters.expression.empty())
  {
    expression_ = parse_expression<dim>(parameters.expression, true, scene.file, "Erosion/Eroded fraction");
    return;
  }
  if (!parameters.zone_polygon.empty())
  {
    polygon_ = parse_pairs(parameters.zone_polygon, scene.file, "Erosion/Zone polygon");
    if (polygon_.size() < 3)
      throw SceneError(scene.file + ": Erosion/Zone polygon: needs at least three corners");
  }
  material_id_ = parameters.zone_material_id;
  z_range_ = parameters.zone_z_range;
  history_ = parse_pairs(parameters.zone_history, scene.file, "Erosion/Zone history");
  if (history_.empty())
    throw SceneError(scene.file + ": Erosion/Zone history: no point given");
  for (std::size_t i = 0; i < history_.size(); ++i)
  {
    if (i > 0 && !(history_[i].first > history_[i - 1].first))
      throw SceneError(scene.file + ": Erosion/Zone history: t must increase");
    if (!(history_[i].second >= 0 && history_[i].second < 1))
      throw SceneError(scene.file + ": Erosion/Zone history: fe = " + std::to_string(history_[i].second) +
                       " lies outside [0, 1)");
  }
}

template <int dim>
double ErodedFractionField<dim>::value(const dealii::Point<dim> &point, dealii::types::material_id material,
                                       double time) const
{
  if (!active_)
    return 0.0;
  if (expression_)
  {
    expression_->set_time(time);
    return expression_->value(point);
  }
  bool inside = material_id_ >= 0 ? material == static_cast<dealii::types::material_id>(material_id_) : inside_polygon(polygon_, point[0], point[1]);
  if (dim == 3 && !z_range_.empty())
    inside = inside && point[dim - 1] >= z_range_[0] && point[dim - 1] <= z_range_[1];
  return inside ? interpolate(history_, time) : 0.0;
}

template class PorePressureField<2>;
template class PorePressureField<3>;
template class ErodedFractionField<2>;
template class ErodedFractionField<3>;
}  // namespace suffusion::fe
