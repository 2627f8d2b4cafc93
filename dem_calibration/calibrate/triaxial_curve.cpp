#include "triaxial_curve.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "input_error.hpp"
#include "suffusion/tools/number_text.hpp"

namespace suffusion::calibration {
namespace {

std::string trimmed(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\"");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r\"");
  return text.substr(first, last - first + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) cells.push_back(trimmed(cell));
  return cells;
}

double median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

void negate(std::vector<double>& values) {
  for (double& v : values) v = -v;
}

}  // namespace

TriaxialCurve read_triaxial_curve(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the triaxial file");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty file (no header)");
  const std::vector<std::string> header = split(line);
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < header.size(); ++i) column.emplace(header[i], i);
  const char* required[] = {"eps_axial", "eps_vol", "p", "q"};
  for (const char* name : required)
    if (!column.count(name)) throw InputError(path + ": column '" + name + "' missing from the header");

  TriaxialCurve curve;
  curve.source = path;
  std::vector<double>* targets[] = {&curve.eps_axial, &curve.eps_vol, &curve.p, &curve.q};
  // Optional state columns are read from the first data row only: the state before shearing.
  const char* state_columns[] = {"e", "porosity", "coordination"};
  std::map<std::string, double> first_row_state;
  for (int number = 2; std::getline(in, line); ++number) {
    if (trimmed(line).empty()) continue;
    const std::vector<std::string> cells = split(line);
    double values[4];
    for (int k = 0; k < 4; ++k) {
      const std::size_t index = column[required[k]];
      if (index >= cells.size() || !tools::parse_finite_number(cells[index], values[k]))
        throw InputError(path + ": line " + std::to_string(number) + ", column '" + required[k] +
                         "': not a finite number");
    }
    if (curve.eps_axial.empty())
      for (const char* name : state_columns) {
        double value = 0;
        const auto it = column.find(name);
        if (it != column.end() && it->second < cells.size() && tools::parse_finite_number(cells[it->second], value))
          first_row_state[name] = value;
      }
    if (!curve.eps_axial.empty() && std::abs(values[0]) == std::abs(curve.eps_axial.back())) continue;
    for (int k = 0; k < 4; ++k) targets[k]->push_back(values[k]);
  }
  if (curve.eps_axial.size() < 2) throw InputError(path + ": column 'eps_axial': fewer than two points (empty curve)");

  // Tension-positive files (a laboratory or FE convention) are turned to compression positive:
  // strains by the sign of the last axial strain, stresses by the sign of the median mean stress.
  if (curve.eps_axial.back() < 0) {
    negate(curve.eps_axial);
    negate(curve.eps_vol);
    curve.flipped_strain = true;
  }
  if (median(curve.p) < 0) {
    negate(curve.p);
    negate(curve.q);
    curve.flipped_stress = true;
  }
  if (median(curve.q) < 0) negate(curve.q);  // q given as σ_radial − σ_axial
  for (std::size_t i = 1; i < curve.eps_axial.size(); ++i)
    if (!(curve.eps_axial[i] > curve.eps_axial[i - 1])) {
      std::ostringstream message;
      message << path << ": column 'eps_axial': not monotonic (" << curve.eps_axial[i] << " after "
              << curve.eps_axial[i - 1] << ", data row " << i + 1 << ")";
      throw InputError(message.str());
    }
  for (double p : curve.p)
    if (!(p > 0)) throw InputError(path + ": column 'p': mean stress must be positive (compression) on every row");

  std::vector<double> confining(curve.p.size());
  for (std::size_t i = 0; i < confining.size(); ++i) confining[i] = curve.p[i] - curve.q[i] / 3;
  curve.confining = median(confining);
  if (first_row_state.count("porosity")) curve.porosity = first_row_state["porosity"];
  if (first_row_state.count("coordination")) curve.coordination = first_row_state["coordination"];
  if (first_row_state.count("e")) {
    curve.void_ratio = first_row_state["e"];
    curve.void_ratio_from_column_e = true;
  } else if (curve.porosity && *curve.porosity > 0 && *curve.porosity < 1)
    curve.void_ratio = *curve.porosity / (1 - *curve.porosity);
  return curve;
}

}  // namespace suffusion::calibration
