#include "load_tests.hpp"

#include "suffusion/tools/number_text.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace suffusion::material
{
namespace
{
constexpr bool strain = false, stress = true;

/// Drives the point and records it; stops at the first step with no equilibrium.
class Runner
{
public:
  Runner(const ChangHicherIntegrator &law, const LoadTestOptions &options)
    : point_(law, law.initial_state(options.p0 * (Vector6() << 1, 1, 1, 0, 0, 0).finished(),
                                    law.parameters().e0)),
      law_(law), max_updates_(options.max_updates)
  {
    point_.tolerance = options.tolerance;
    point_.max_substeps = options.max_substeps;
    record("start");
  }

  bool step(const ControlledStep &controlled, const std::string &stage)
  {
    if (!point_.apply(controlled))
    {
      result.failed = true;
      result.failure_reason = "no equilibrium during " + stage;
      return false;
    }
    if (max_updates_ > 0 && point_.updates() > max_updates_)
    {
      result.failed = true;
      result.failure_reason = "update budget exceeded during " + stage;
      return false;
    }
    record(stage);
    return true;
  }

  const MaterialPoint &point() const { return point_; }
  LoadTestResult result;

  void finish() { result.updates = point_.updates(); }

private:
  void record(const std::string &stage)
  {
    LoadRecord r;
    r.step = static_cast<int>(result.records.size());
    r.stage = stage;
    r.strain = point_.strain();
    r.stress = point_.state().stress;
    r.void_ratio = point_.state().void_ratio;
    r.eroded_fraction = point_.state().eroded_fraction;
    r.mobilised = law_.max_mobilised_ratio(point_.state());
    result.records.push_back(r);
  }

  MaterialPoint point_;
  const ChangHicherIntegrator &law_;
  long max_updates_;
};

/// A step with the given control of the normal components and zero shear strain.
ControlledStep normal_step(std::array<bool, 3> control, const Vector3 &strain_increment,
                           const Vector3 &stress_end, double fe)
{
  ControlledStep s;
  for (int a = 0; a < 3; ++a)
  {
    s.stress_controlled[a] = control[a];
    s.strain_increment[a] = strain_increment[a];
    s.stress_end[a] = stress_end[a];
  }
  s.eroded_fraction_end = fe;
  return s;
}

void drained_triaxial(Runner &run, double lateral, double axial_strain, int steps,
                      const std::string &stage)
{
  const double fe = run.point().state().eroded_fraction;
  for (int i = 0; i < steps; ++i)
    if (!run.step(normal_step({strain, stress, stress}, {axial_strain / steps, 0, 0},
                              {0, lateral, lateral}, fe),
                  stage))
      return;
}

void erosion(Runner &run, const LoadTestOptions &o)
{
  // Stress-controlled loading to η: σ1 = σ3 (3 + 2η)/(3 − η) at constant σ3 = p0.
  const double lateral = o.p0;
  const double axial = lateral * (3 + 2 * o.eta) / (3 - o.eta);
  const int loading_steps = 100;
  for (int i = 1; i <= loading_steps; ++i)
  {
    const double s1 = lateral + (axial - lateral) * i / loading_steps;
    if (!run.step(normal_step({stress, stress, stress}, {0, 0, 0}, {s1, lateral, lateral}, 0), "loading"))
      return;
  }
  const double axial_at_start = run.point().strain()[0];
  const int steps = o.steps > 0 ? o.steps : 500;
  for (int i = 1; i <= steps; ++i)
  {
    const double fe = o.fe_max * i / steps;
    const bool ok =
      run.step(normal_step({stress, stress, stress}, {0, 0, 0}, {axial, lateral, lateral}, fe), "erosion");
    if (!ok || run.point().strain()[0] - axial_at_start > o.failure_strain)
    {
      run.result.failed = true;
      run.result.fe_at_failure = run.point().state().eroded_fraction;
      if (ok)
        run.result.failure_reason = "runaway axial strain during erosion";
      return;
    }
  }
  if (o.continue_axial_strain > 0)
    drained_triaxial(run, lateral, o.continue_axial_strain, 250, "triaxial-after-erosion");
}

void path_file(Runner &run, const std::string &file)
{
  std::ifstream in(file);
  if (!in)
    throw std::invalid_argument(file + ": cannot open the path file");
  std::string line;
  std::getline(in, line);
  const std::string header = "fe,mode11,inc11,mode22,inc22,mode33,inc33,mode12,inc12,mode13,inc13,mode23,inc23";
  std::string compact = line;
  compact.erase(std::remove_if(compact.begin(), compact.end(), ::isspace), compact.end());
  if (compact != header)
    throw std::invalid_argument(file + ": line 1: header must be '" + header + "'");
  std::vector<ControlledStep> steps;  // stress_end holds the stress increments until applied
  for (int number = 2; std::getline(in, line); ++number)
  {
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    std::stringstream cells(line);
    std::string cell;
    std::vector<std::string> fields;
    while (std::getline(cells, cell, ','))
    {
      cell.erase(std::remove_if(cell.begin(), cell.end(), ::isspace), cell.end());
      fields.push_back(cell);
    }
    auto where = [&](int column) {
      return file + ": line " + std::to_string(number) + ", column " + std::to_string(column + 1) + ": ";
    };
    if (fields.size() != 13)
      throw std::invalid_argument(where(0) + "expected 13 fields, got " + std::to_string(fields.size()));
    auto number_at = [&](int column) {
      double value = 0;
      if (!suffusion::tools::parse_finite_number(fields[column], value))
        throw std::invalid_argument(where(column) + "'" + fields[column] + "' is not a finite number");
      return value;
    };
    ControlledStep s;
    s.eroded_fraction_end = number_at(0);
    if (!(s.eroded_fraction_end >= 0 && s.eroded_fraction_end < 1))
      throw std::invalid_argument(where(0) + "fe must lie in [0, 1)");
    for (int a = 0; a < 6; ++a)
    {
      const std::string &mode = fields[1 + 2 * a];
      const double increment = number_at(2 + 2 * a);
      if (mode == "stress")
      {
        s.stress_controlled[a] = true;
        s.stress_end[a] = increment;
      }
      else if (mode == "strain")
      {
        // Shear strains are engineering shears in the library; the file gives tensor components.
        s.strain_increment[a] = a < 3 ? increment : 2 * increment;
      }
      else
        throw std::invalid_argument(where(1 + 2 * a) + "mode must be 'strain' or 'stress', got '" + mode + "'");
    }
    steps.push_back(s);
  }
  if (steps.empty())
    throw std::invalid_argument(file + ": no steps");
  for (ControlledStep &s : steps)
  {
    // Stress increments are relative to the stress reached, whatever controlled it before.
    for (int a = 0; a < 6; ++a)
      if (s.stress_controlled[a])
        s.stress_end[a] += run.point().state().stress[a];
    if (!run.step(s, "path"))
      return;
  }
}
}  // namespace

std::vector<std::string> load_test_names()
{
  return {"isotropic", "drained-triaxial", "undrained-triaxial", "oedometer", "erosion"};
}

double stress_ratio(const Vector6 &s)
{
  const double p = mean_stress(s);
  return p > 0 ? deviatoric_stress(s) / p : 0.0;
}

double friction_angle_deg(double eta)
{
  // Triaxial compression: sin φ = 3η / (6 + η).
  return std::asin(std::clamp(3 * eta / (6 + eta), -1.0, 1.0)) * 180.0 / M_PI;
}

LoadTestResult run_load_test(const ChangHicherIntegrator &law, const std::string &test,
                             const LoadTestOptions &o)
{
  const auto clock_start = std::chrono::steady_clock::now();
  Runner run(law, o);
  const double p0 = o.p0;
  if (test == "isotropic")
  {
    // Loading to 10 p0 and unloading back, in equal ratios of stress.
    const int steps = o.steps > 0 ? o.steps : 100;
    for (int i = 1; i <= 2 * steps; ++i)
    {
      const int k = i <= steps ? i : 2 * steps - i;
      const double p = p0 * std::pow(10.0, double(k) / steps);
      if (!run.step(normal_step({stress, stress, stress}, {0, 0, 0}, {p, p, p}, 0),
                    i <= steps ? "loading" : "unloading"))
        break;
    }
  }
  else if (test == "drained-triaxial")
    drained_triaxial(run, p0, o.axial_strain, o.steps > 0 ? o.steps : 500, "triaxial");
  else if (test == "undrained-triaxial")
  {
    const int steps = o.steps > 0 ? o.steps : 500;
    const double d = o.axial_strain / steps;
    for (int i = 0; i < steps; ++i)
      if (!run.step(normal_step({strain, strain, strain}, {d, -0.5 * d, -0.5 * d}, {0, 0, 0}, 0), "undrained"))
        break;
  }
  else if (test == "oedometer")
  {
    const int steps = o.steps > 0 ? o.steps : 200;
    const double d = o.axial_strain / steps;
    for (int i = 0; i < steps; ++i)
      if (!run.step(normal_step({strain, strain, strain}, {d, 0, 0}, {0, 0, 0}, 0), "oedometer"))
        break;
  }
  else if (test == "erosion")
    erosion(run, o);
  else
    path_file(run, test);
  run.finish();
  run.result.wall_seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return run.result;
}
}  // namespace suffusion::material
