#pragma once
// Scalar fit targets (suffusion-calibrate --targets FILE.json): figures a paper prints about its
// law, each computed from the point driver's runs as material/scripts/showcase.py computes it
// (material/driver/strength_measures). The file:
//   {"p0": 100e3, "envelope_pressures": [50e3, 100e3, 200e3], "fe_max": 0.05,
//    "degraded_stress_ratios": [0, 0.31, 0.57, 0.72, 0.75, 0.78, 0.86],
//    "targets": {"envelope_friction_deg": 24.1, "degraded_friction_deg": {"value": 19.3, "scale": 0.1},
//                "peak_contraction": 0.004, "critical_state_ratio": 0.72}}
// Every key but "targets" is optional (defaults above); a target is a number or {value, scale}.
// The residual of a target is (law − value) / scale; the scale defaults to |value| (a relative
// residual), or 1 for a value of 0.
#include <optional>
#include <string>
#include <vector>

#include "load_tests.hpp"

namespace suffusion::calibration {

enum class TargetKind {
  envelope_friction_deg,  ///< Mohr–Coulomb envelope of the peaks at envelope_pressures [deg]
  degraded_friction_deg,  ///< largest peak of the triaxials after erosion to fe_max at p0 [deg]
  peak_contraction,       ///< largest ε_v (compression positive) of the drained triaxial at p0
  critical_state_ratio,   ///< q/p at the end of the drained triaxial to 25 % at p0
};

struct ScalarTarget {
  std::string name;
  TargetKind kind = TargetKind::envelope_friction_deg;
  double value = 0, scale = 1;
};

struct TargetSet {
  std::string source;  ///< the file
  double p0 = 100e3;
  std::vector<double> envelope_pressures = {50e3, 100e3, 200e3};
  double fe_max = 0.05;
  /// Where the degraded samples are eroded from (showcase.py's: the seed's seven).
  std::vector<double> degraded_stress_ratios = {0, 0.31, 0.57, 0.72, 0.75, 0.78, 0.86};
  std::vector<ScalarTarget> targets;
};

/// The names a targets file may use, in the order of TargetKind.
std::vector<std::string> target_names();

/// Reads and checks a targets file. Throws InputError naming the file and the key for a missing
/// or unreadable file, bad JSON, an unknown key, a non-finite, mistyped or
/// out-of-range value, or no target at all.
TargetSet read_targets(const std::string& path);

/// The law's value of one target; empty where the law finds no equilibrium before a run's end
/// (`limits`: the tolerance and budgets of each run).
std::optional<double> target_value(const ScalarTarget& target, const TargetSet& set, const material::ChangHicherIntegrator& law,
                                   const material::LoadTestOptions& limits = {});

}  // namespace suffusion::calibration
