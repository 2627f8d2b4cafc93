#include "scalar_targets.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "input_error.hpp"
#include "strength_measures.hpp"

namespace suffusion::calibration {
namespace {

using nlohmann::json;

/// A finite number at `key` of `object`, or InputError naming the file and the key.
double finite_number(const json& value, const std::string& file, const std::string& key) {
  if (!value.is_number() || !std::isfinite(value.get<double>()))
    throw InputError(file + ": key '" + key + "': expected a finite number, got " + value.dump());
  return value.get<double>();
}

double positive_number(const json& value, const std::string& file, const std::string& key) {
  const double number = finite_number(value, file, key);
  if (!(number > 0)) throw InputError(file + ": key '" + key + "': must be positive, got " + value.dump());
  return number;
}

ScalarTarget read_target(const std::string& name, const json& entry, const std::string& file) {
  const std::vector<std::string> names = target_names();
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) {
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    throw InputError(file + ": key 'targets." + name + "': unknown target (known: " + known + ")");
  }
  ScalarTarget target;
  target.name = name;
  target.kind = static_cast<TargetKind>(found - names.begin());
  const std::string key = "targets." + name;
  std::optional<double> scale;
  if (entry.is_object()) {
    for (const auto& [field, value] : entry.items()) {
      if (field == "value")
        target.value = finite_number(value, file, key + ".value");
      else if (field == "scale")
        scale = positive_number(value, file, key + ".scale");
      else
        throw InputError(file + ": key '" + key + "." + field + "': unknown (expected value, scale)");
    }
    if (!entry.contains("value")) throw InputError(file + ": key '" + key + ".value': missing");
  } else {
    target.value = finite_number(entry, file, key);
  }
  target.scale = scale ? *scale : (target.value != 0 ? std::abs(target.value) : 1.0);
  return target;
}

}  // namespace

std::vector<std::string> target_names() {
  return {"envelope_friction_deg", "degraded_friction_deg", "peak_contraction", "critical_state_ratio"};
}

TargetSet read_targets(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the targets file");
  json document;
  try {
    document = json::parse(in);
  } catch (const json::parse_error& error) {
    throw InputError(path + ": not valid JSON (" + std::string(error.what()) + ")");
  }
  if (!document.is_object()) throw InputError(path + ": expected a JSON object");
  TargetSet set;
  set.source = path;
  for (const auto& [key, value] : document.items()) {
    if (key == "p0") {
      set.p0 = positive_number(value, path, key);
    } else if (key == "fe_max") {
      set.fe_max = positive_number(value, path, key);
      if (set.fe_max >= 1) throw InputError(path + ": key 'fe_max': must be below 1, got " + value.dump());
    } else if (key == "envelope_pressures") {
      if (!value.is_array() || value.size() < 2)
        throw InputError(path + ": key 'envelope_pressures': expected at least two pressures");
      set.envelope_pressures.clear();
      for (std::size_t i = 0; i < value.size(); ++i)
        set.envelope_pressures.push_back(positive_number(value[i], path, key + "[" + std::to_string(i) + "]"));
      if (std::set<double>(set.envelope_pressures.begin(), set.envelope_pressures.end()).size() < 2)
        throw InputError(path + ": key 'envelope_pressures': needs two different pressures");
    } else if (key == "degraded_stress_ratios") {
      if (!value.is_array() || value.empty())
        throw InputError(path + ": key 'degraded_stress_ratios': expected a list of stress ratios");
      set.degraded_stress_ratios.clear();
      for (std::size_t i = 0; i < value.size(); ++i) {
        const std::string name = key + "[" + std::to_string(i) + "]";
        const double eta = finite_number(value[i], path, name);
        if (!(eta >= 0 && eta < 3))
          throw InputError(path + ": key '" + name + "': a stress ratio in [0, 3), got " + value[i].dump());
        set.degraded_stress_ratios.push_back(eta);
      }
    } else if (key == "targets") {
      if (!value.is_object() || value.empty())
        throw InputError(path + ": key 'targets': expected an object with at least one target");
      for (const auto& [name, entry] : value.items()) set.targets.push_back(read_target(name, entry, path));
    } else {
      throw InputError(path + ": key '" + key + "': unknown (expected p0, envelope_pressures, fe_max, degraded_stress_ratios, targets)");
    }
  }
  if (set.targets.empty()) throw InputError(path + ": key 'targets': missing");
  return set;
}

std::optional<double> target_value(const ScalarTarget& target, const TargetSet& set, const material::ChangHicherIntegrator& law,
                                   const material::LoadTestOptions& limits) {
  switch (target.kind) {
    case TargetKind::envelope_friction_deg:
      return material::intact_envelope_friction_deg(law, set.envelope_pressures, limits);
    case TargetKind::degraded_friction_deg:
      return material::degraded_friction_deg(law, set.p0, set.fe_max, set.degraded_stress_ratios, limits);
    case TargetKind::peak_contraction:
      return material::peak_contraction(law, set.p0, limits);
    case TargetKind::critical_state_ratio:
      return material::final_stress_ratio(law, set.p0, limits);
  }
  return std::nullopt;
}

}  // namespace suffusion::calibration
