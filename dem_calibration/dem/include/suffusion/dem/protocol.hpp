#pragma once
// What the protocol steps share: observer hooks (records, progress, removals, snapshots), the
// equilibrium test and the quasi-static strain rate from an inertial number.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "suffusion/dem/measures.hpp"
#include "suffusion/dem/scene.hpp"

namespace suffusion::dem {

struct Progress {
  std::string stage;
  std::string quantity;  // "stress ratio", "axial strain", "fe", ...
  double value = 0.0;
  double target = 0.0;
  double unbalanced = 0.0;
  double steps_per_second = 0.0;
  double seconds_left = -1.0;  // < 0: unknown
  std::uint64_t step = 0;
};

struct Hooks {
  std::function<void(const Scene&, const Measures&, const std::string& stage)> record;
  std::function<void(const Progress&)> progress;
  // identifier, radius, m^p / mean m^p of the candidates, fe after the removal
  std::function<void(std::uint32_t, double, double, double)> removed;
  std::function<void(const Scene&, const std::string& label)> snapshot;
};

struct EquilibriumCriteria {
  double unbalanced = 0.01;        // unbalanced force ratio threshold (Yade's default)
  double stress_tolerance = 0.01;  // |sigma_wall / target - 1| for stress-controlled walls
  int check_interval = 100;        // steps between checks
};

// True when the unbalanced ratio and every stress-controlled wall satisfy the criteria.
bool in_equilibrium(const Scene& scene, const Measures& m, const EquilibriumCriteria& criteria);

// eps_dot = I / (d_mean sqrt(rho / p)).
double strain_rate_for_inertial_number(const Scene& scene, double inertial_number, double pressure);
double inertial_number(const Scene& scene, double strain_rate, double pressure);

// Throttled progress reporting (at most every `interval` seconds of wall time).
class ProgressClock {
 public:
  explicit ProgressClock(double interval = 0.5);
  bool due();
  double elapsed() const;

 private:
  std::chrono::steady_clock::time_point start_, last_;
  double interval_;
};

// Runs steps until equilibrium (checked every criteria.check_interval steps, also before the first
// step). Returns the steps taken, or -1 if `budget` steps did not suffice or `abort` returned true.
long long run_to_equilibrium(Scene& scene, const EquilibriumCriteria& criteria, std::uint64_t budget,
                             const Hooks& hooks, const std::string& stage,
                             const std::function<bool(const Measures&)>& abort = {},
                             std::uint64_t record_interval = 0);

}  // namespace suffusion::dem
