// suffusion-dem: the compact DEM's command-line tool (argument parsing, progress, files only).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "output_files.hpp"
#include "suffusion/dem/dem.hpp"
#include "suffusion/tools/interruption.hpp"
#include "suffusion/tools/numeric_option.hpp"

namespace dem = suffusion::dem;
using dem::tools::TimeSeries;
using nlohmann::json;
using suffusion::tools::closed;
using suffusion::tools::numeric_option;
using suffusion::tools::open;
using suffusion::tools::open_high;
using suffusion::tools::open_low;

namespace {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Common {
  int threads = 0;
  std::string vtk_directory;
  bool progress = isatty(STDERR_FILENO) != 0;
  bool no_progress = false;
  std::string summary;
};

void add_common(CLI::App* app, Common& c) {
  app->add_option("--threads", c.threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(numeric_option(closed(1, 1024)));
  app->add_option("--vtk", c.vtk_directory, "directory for VTK particle snapshots (.vtu)");
  app->add_flag("--progress", c.progress, "progress line on stderr (default: on when stderr is a terminal)");
  app->add_flag("--no-progress", c.no_progress, "no progress line");
  app->add_option("--summary", c.summary, "summary JSON file");
}

std::string format_seconds(double s) {
  if (s < 0 || !std::isfinite(s)) return "?";
  char buffer[32];
  if (s < 60) std::snprintf(buffer, sizeof buffer, "%.0fs", s);
  else if (s < 3600) std::snprintf(buffer, sizeof buffer, "%dm%02ds", int(s) / 60, int(s) % 60);
  else std::snprintf(buffer, sizeof buffer, "%dh%02dm", int(s) / 3600, (int(s) % 3600) / 60);
  return buffer;
}

dem::Hooks make_hooks(const Common& c, std::size_t particles) {
  dem::Hooks hooks;
  if (c.progress && !c.no_progress) {
    hooks.progress = [particles](const dem::Progress& p) {
      std::fprintf(stderr, "\r\033[K[%s] %s %.4g/%.4g | unbalanced %.3g | %.0f steps/s (%.2f us/particle-step) | left %s",
                   p.stage.c_str(), p.quantity.c_str(), p.value, p.target, p.unbalanced, p.steps_per_second,
                   p.steps_per_second > 0 ? 1e6 / (p.steps_per_second * double(particles)) : 0.0,
                   format_seconds(p.seconds_left).c_str());
      std::fflush(stderr);
    };
  }
  return hooks;
}

void end_progress(const Common& c) {
  if (c.progress && !c.no_progress) std::fprintf(stderr, "\n");
}

void prepare_vtk(const Common& c, dem::Hooks& hooks) {
  if (c.vtk_directory.empty()) return;
  std::error_code error;
  std::filesystem::create_directories(c.vtk_directory, error);
  if (error) throw UsageError("--vtk " + c.vtk_directory + ": cannot create directory (" + error.message() + ")");
  auto counter = std::make_shared<int>(0);
  const std::string dir = c.vtk_directory;
  hooks.snapshot = [dir, counter](const dem::Scene& scene, const std::string& label) {
    char name[64];
    std::snprintf(name, sizeof name, "/particles_%03d_", (*counter)++);
    dem::write_vtu(scene, dir + name + label + ".vtu");
  };
}

void check_output(const std::string& path, const std::string& option) {
  if (path.empty()) return;
  const std::filesystem::path p(path);
  const auto parent = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(parent))
    throw UsageError(option + " " + path + ": directory " + parent.string() + " does not exist");
}

dem::Scene load_pack(const std::string& path) {
  if (!std::filesystem::exists(path)) throw UsageError("--in " + path + ": file does not exist");
  try {
    return dem::read_checkpoint(path);
  } catch (const dem::CheckpointError& e) {
    throw UsageError(std::string("--in ") + e.what());
  }
}

json base_summary(const dem::Scene& scene, const dem::Measures& initial, double wall_seconds, double particle_steps,
                  std::uint64_t steps) {
  json j;
  j["n_particles"] = scene.particles.size();
  j["porosity"] = initial.porosity;
  j["coordination"] = initial.coordination;
  j["mechanical_coordination"] = initial.mechanical_coordination;
  j["steps"] = steps;
  j["wall_seconds"] = wall_seconds;
  j["us_per_particle_step"] = particle_steps > 0 ? wall_seconds * 1e6 / particle_steps : 0.0;
  j["threads"] = omp_get_max_threads();
  j["time_step"] = scene.time_step;
  j["version"] = SUFFUSION_VERSION;
  return j;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---- pack -------------------------------------------------------------------------------------
struct PackOptions {
  std::size_t n = 0;
  double p0 = 100e3;
  std::uint64_t seed = 1;
  std::string out;
  double compaction_friction = 0.0;  // densest packing; matches the seed porosity best
  double friction = 35.0;
  double d_min = 0.5e-3, d_max = 1.5e-3;
  double radius_mean = 0.0, radius_spread = 0.3;
  std::string grading_file;
  double density = 2600.0;
  double stiffness = 250e6, stiffness_ratio = 0.5;
  double damping = 0.2, dt_fraction = 0.3, unbalanced = 0.01;
  std::string csv;
};

int run_pack(const PackOptions& o, const Common& c) {
  check_output(o.out, "--out");
  check_output(c.summary, "--summary");
  check_output(o.csv, "--csv");
  if (o.d_min <= 0 || o.d_max <= o.d_min) throw UsageError("--d-min/--d-max: need 0 < d_min < d_max");
  if (o.radius_spread <= 0 || o.radius_spread >= 1) throw UsageError("--radius-spread: must be in (0, 1)");
  // 0 switches the radius grading off; a radius it does switch on obeys --d-min's smallest grain.
  const auto radius_range = closed(0.5e-6, 0.5, "m");
  if (o.radius_mean > 0 && !radius_range.contains(o.radius_mean))
    throw UsageError("--radius-mean: " + radius_range.violation(o.radius_mean) + " (or 0: off)");
  const auto t0 = std::chrono::steady_clock::now();
  dem::GenerationParameters g;
  g.count = o.n;
  g.seed = o.seed;
  g.density = o.density;
  if (!o.grading_file.empty()) {
    try {
      g.grading = dem::Grading::from_csv(o.grading_file);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--grading ") + e.what());
    }
  } else if (o.radius_mean > 0) {
    g.grading = dem::Grading::uniform_radius(o.radius_mean, o.radius_spread);
  } else {
    g.grading = dem::Grading::uniform_diameter(o.d_min, o.d_max);
  }
  dem::Scene scene = dem::generate(g);
  scene.law.stiffness_per_diameter = o.stiffness;
  scene.law.stiffness_ratio = o.stiffness_ratio;
  scene.integrator.damping = o.damping;
  scene.time_step_fraction = o.dt_fraction;
  scene.update_time_step();
  dem::CompactionParameters cp;
  cp.target_stress = o.p0;
  cp.compaction_friction_deg = o.compaction_friction;
  cp.friction_deg = o.friction;
  cp.equilibrium.unbalanced = o.unbalanced;
  dem::Hooks hooks = make_hooks(c, scene.particles.size());
  prepare_vtk(c, hooks);
  std::optional<TimeSeries> series;
  if (!o.csv.empty()) {
    series.emplace(o.csv);
    hooks.record = [&](const dem::Scene& s, const dem::Measures& m, const std::string& stage) {
      series->row(s.step_count, s.time, m, stage);
    };
  }
  const dem::CompactionResult r = dem::compact(scene, cp, hooks);
  end_progress(c);
  scene.compute_forces();
  const dem::Measures m = dem::measure(scene);
  if (series) {
    series->row(scene.step_count, scene.time, m, "packed");
    series->commit();
  }
  dem::write_checkpoint(scene, o.out);
  if (hooks.snapshot) hooks.snapshot(scene, "packed");
  const double wall = seconds_since(t0);
  if (!c.summary.empty()) {
    json j = base_summary(scene, m, wall, scene.particle_steps, scene.step_count);
    j["peak_eta"] = m.eta;
    j["peak_friction_deg"] = dem::friction_angle_deg(m.eta);
    j["final_eta"] = m.eta;
    j["failed"] = !r.converged;
    j["fe_at_failure"] = nullptr;
    j["p"] = m.p;
    j["love_weber_p"] = m.love_weber_p;
    j["unbalanced"] = m.unbalanced;
    j["expansion_steps"] = r.expansion_steps;
    j["stabilisation_steps"] = r.stabilisation_steps;
    j["compaction_friction_deg"] = o.compaction_friction;
    j["mean_diameter"] = 2.0 * scene.particles.mean_radius();
    suffusion::tools::write_file_atomically(c.summary, j.dump(2) + "\n");
  }
  std::fprintf(stderr, "pack: %zu spheres, porosity %.4f, coordination %.3f, p %.4g Pa, %s\n",
               scene.particles.size(), m.porosity, m.coordination, m.p, r.converged ? "stable" : "NOT converged");
  return 0;
}

// ---- triaxial ---------------------------------------------------------------------------------
struct TriaxialOptions {
  std::string in, out, save;
  double p3 = 100e3;
  double axial_strain = 0.25;
  double inertial = 1e-3;
  double strain_rate = 0.0;
  double record = 1e-3;
  double damping = -1.0;
};

json triaxial_summary(const dem::Scene& scene, const dem::Measures& initial, const dem::Measures& final_state,
                      double peak_eta, double wall, double particle_steps, std::uint64_t steps) {
  json j = base_summary(scene, initial, wall, particle_steps, steps);
  j["peak_eta"] = peak_eta;
  j["peak_friction_deg"] = dem::friction_angle_deg(peak_eta);
  j["final_eta"] = final_state.eta;
  j["final_friction_deg"] = dem::friction_angle_deg(final_state.eta);
  j["eps_axial_final"] = final_state.strain[2];
  j["eps_vol_final"] = final_state.volumetric_strain;
  j["porosity_final"] = final_state.porosity;
  j["coordination_final"] = final_state.coordination;
  return j;
}

int run_triaxial(const TriaxialOptions& o, const Common& c) {
  check_output(o.out, "--out");
  check_output(c.summary, "--summary");
  check_output(o.save, "--save");
  dem::Scene scene = load_pack(o.in);
  if (o.damping >= 0) scene.integrator.damping = o.damping;
  const auto t0 = std::chrono::steady_clock::now();
  const double particle_steps0 = scene.particle_steps;
  const std::uint64_t step0 = scene.step_count;
  scene.compute_forces();
  const dem::Measures initial = dem::measure(scene);
  TimeSeries series(o.out);
  dem::Hooks hooks = make_hooks(c, scene.particles.size());
  prepare_vtk(c, hooks);
  hooks.record = [&](const dem::Scene& s, const dem::Measures& m, const std::string& stage) {
    series.row(s.step_count, s.time, m, stage);
  };
  if (hooks.snapshot) hooks.snapshot(scene, "initial");
  dem::TriaxialParameters tp;
  tp.confining_stress = o.p3;
  tp.axial_strain = o.axial_strain;
  tp.inertial_number = o.inertial;
  tp.strain_rate = o.strain_rate;
  tp.record_strain_interval = o.record;
  const dem::TriaxialResult r = dem::triaxial(scene, tp, hooks);
  end_progress(c);
  scene.compute_forces();
  const dem::Measures final_state = dem::measure(scene);
  series.row(scene.step_count, scene.time, final_state, "final");
  series.commit();
  if (hooks.snapshot) hooks.snapshot(scene, "final");
  if (!o.save.empty()) dem::write_checkpoint(scene, o.save);
  const double wall = seconds_since(t0);
  if (!c.summary.empty()) {
    json j = triaxial_summary(scene, initial, final_state, r.peak_eta, wall, scene.particle_steps - particle_steps0,
                              scene.step_count - step0);
    j["failed"] = false;
    j["fe_at_failure"] = nullptr;
    j["strain_rate"] = r.strain_rate;
    j["inertial_number"] = r.inertial_number;
    j["p3"] = o.p3;
    suffusion::tools::write_file_atomically(c.summary, j.dump(2) + "\n");
  }
  return 0;
}

// ---- erode ------------------------------------------------------------------------------------
struct ErodeOptions {
  std::string in, out, save, removed;
  double eta = 0.0;
  std::string criterion;
  double fe_max = 0.05;
  double p3 = 0.0;
  double inertial = 1e-3;
  double batch_fe = 0.0;
  std::uint64_t budget = 200000;
  double failure_strain = 0.2;
  double continue_strain = 0.0;
  double unbalanced = 0.01;
};

int run_erode(const ErodeOptions& o, const Common& c) {
  check_output(o.out, "--out");
  check_output(c.summary, "--summary");
  check_output(o.save, "--save");
  check_output(o.removed, "--removed");
  if (o.criterion != "size" && o.criterion != "size-load")
    throw UsageError("--criterion " + o.criterion + ": must be 'size' or 'size-load'");
  dem::Scene scene = load_pack(o.in);
  const auto t0 = std::chrono::steady_clock::now();
  const double particle_steps0 = scene.particle_steps;
  const std::uint64_t step0 = scene.step_count;
  scene.compute_forces();
  const dem::Measures initial = dem::measure(scene);
  double p3 = o.p3;
  if (p3 <= 0.0) p3 = scene.walls.wall[0].target_stress > 0 ? scene.walls.wall[0].target_stress : initial.p;
  TimeSeries series(o.out);
  std::optional<suffusion::tools::AtomicFile> removed;
  if (!o.removed.empty()) {
    removed.emplace(o.removed);
    removed->stream() << "identifier,radius,mp_normalised,fe\n" << std::setprecision(10);
  }
  dem::Hooks hooks = make_hooks(c, scene.particles.size());
  prepare_vtk(c, hooks);
  hooks.record = [&](const dem::Scene& s, const dem::Measures& m, const std::string& stage) {
    series.row(s.step_count, s.time, m, stage);
  };
  if (removed)
    hooks.removed = [&](std::uint32_t id, double r, double mp, double fe) {
      removed->stream() << id << ',' << r << ',' << dem::tools::finite(mp, "m^p") << ',' << fe << '\n';
    };
  if (hooks.snapshot) hooks.snapshot(scene, "initial");
  dem::ExtractionParameters ep;
  ep.eta = o.eta;
  ep.criterion = o.criterion == "size" ? dem::ExtractionCriterion::size : dem::ExtractionCriterion::size_load;
  ep.fe_max = o.fe_max;
  ep.batch_fe = o.batch_fe;
  ep.equilibrium_budget = o.budget;
  ep.failure_axial_strain = o.failure_strain;
  ep.continue_axial_strain = o.continue_strain;
  ep.equilibrium.unbalanced = o.unbalanced;
  ep.loading.confining_stress = p3;
  ep.loading.inertial_number = o.inertial;
  series.row(scene.step_count, scene.time, initial, "initial");
  const dem::ExtractionResult r = dem::extract(scene, ep, hooks);
  end_progress(c);
  scene.compute_forces();
  const dem::Measures final_state = dem::measure(scene);
  series.row(scene.step_count, scene.time, final_state, "final");
  series.commit();
  if (removed) removed->commit();
  if (hooks.snapshot) hooks.snapshot(scene, "final");
  if (!o.save.empty()) dem::write_checkpoint(scene, o.save);
  const double wall = seconds_since(t0);
  if (!c.summary.empty()) {
    json j = triaxial_summary(scene, initial, final_state, r.peak_eta, wall, scene.particle_steps - particle_steps0,
                              scene.step_count - step0);
    j["failed"] = r.failed;
    j["fe_at_failure"] = r.fe_at_failure >= 0 ? json(r.fe_at_failure) : json(nullptr);
    j["failure_reason"] = r.failure_reason;
    j["eta_target"] = o.eta;
    j["eta_hold"] = r.eta_hold;
    j["criterion"] = o.criterion;
    j["fe_final"] = r.fe;
    j["removed"] = r.removed;
    j["removed_floating"] = r.removed_floating;
    j["p3"] = p3;
    j["batch_fe"] = o.batch_fe;
    suffusion::tools::write_file_atomically(c.summary, j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  suffusion::tools::exit_cleanly_on_interruption();
  CLI::App app{"suffusion-dem: compact DEM for the seed's triaxial and particle-extraction experiments"};
  app.set_version_flag("--version", std::string("suffusion-dem ") + SUFFUSION_VERSION);
  app.require_subcommand(1);
  Common common;
  PackOptions pack;
  TriaxialOptions tri;
  ErodeOptions ero;

  CLI::App* p = app.add_subcommand("pack", "generate and compact a sample (radius expansion), write a checkpoint");
  p->add_option("--n", pack.n, "number of spheres")->required()->check(numeric_option(closed(2, 50e6)));
  p->add_option("--p0", pack.p0, "isotropic stress (Pa)")->capture_default_str()->check(numeric_option(closed(100, 100e6, "Pa")));
  p->add_option("--seed", pack.seed, "random seed")->capture_default_str()->check(numeric_option(closed(0, 1e18)));
  p->add_option("--out", pack.out, "checkpoint file to write")->required();
  p->add_option("--compaction-friction", pack.compaction_friction, "friction angle during compaction (deg)")->capture_default_str()
      ->check(numeric_option(closed(0, 89, "deg")));
  p->add_option("--friction", pack.friction, "testing friction angle (deg)")->capture_default_str()->check(numeric_option(closed(0, 89, "deg")));
  p->add_option("--d-min", pack.d_min, "smallest diameter (m), uniform-in-diameter grading")->capture_default_str()
      ->check(numeric_option(closed(1e-6, 1, "m")));
  p->add_option("--d-max", pack.d_max, "largest diameter (m)")->capture_default_str()->check(numeric_option(closed(1e-6, 1, "m")));
  p->add_option("--radius-mean", pack.radius_mean, "Yade-like grading: radius uniform in mean*(1 +- spread) (0: the diameter grading)")
      ->check(numeric_option(closed(0, 0.5, "m")));
  p->add_option("--radius-spread", pack.radius_spread, "spread of --radius-mean")->capture_default_str()->check(numeric_option(open(0, 1)));
  p->add_option("--grading", pack.grading_file, "grading CSV: diameter,percent_passing")->check(CLI::ExistingFile);
  p->add_option("--density", pack.density, "solid density (kg/m3)")->capture_default_str()
      ->check(numeric_option(closed(100, 30e3, "kg/m3")));
  p->add_option("--kn-over-d", pack.stiffness, "k_n / D (Pa)")->capture_default_str()->check(numeric_option(closed(100e3, 100e9, "Pa")));
  p->add_option("--kt-over-kn", pack.stiffness_ratio, "k_t / k_n")->capture_default_str()->check(numeric_option(closed(0, 10)));
  p->add_option("--damping", pack.damping, "Cundall local damping (> 0: an undamped packing never comes to rest)")
      ->capture_default_str()
      ->check(numeric_option(open_low(0, 0.99)));
  p->add_option("--dt-fraction", pack.dt_fraction, "time step / sqrt(m_min/k_max)")->capture_default_str()->check(numeric_option(closed(0.01, 1)));
  p->add_option("--unbalanced", pack.unbalanced, "equilibrium threshold on the unbalanced force ratio")->capture_default_str()
      ->check(numeric_option(closed(1e-6, 1)));
  p->add_option("--csv", pack.csv, "time series of the compaction (optional)");
  add_common(p, common);

  CLI::App* t = app.add_subcommand("triaxial", "drained triaxial compression (axial z, servo lateral walls)");
  t->add_option("--in", tri.in, "packing checkpoint")->required();
  t->add_option("--p3", tri.p3, "confining stress (Pa)")->capture_default_str()->check(numeric_option(closed(100, 100e6, "Pa")));
  t->add_option("--axial-strain", tri.axial_strain, "final axial strain")->capture_default_str()->check(numeric_option(closed(1e-6, 0.9)));
  t->add_option("--out", tri.out, "time series CSV")->required();
  t->add_option("--inertial-number", tri.inertial, "inertial number setting the strain rate")->capture_default_str()
      ->check(numeric_option(closed(1e-7, 1)));
  t->add_option("--strain-rate", tri.strain_rate, "axial strain rate (1/s), overrides --inertial-number")
      ->check(numeric_option(closed(0, 1e3, "1/s")));
  t->add_option("--record", tri.record, "axial strain between records")->capture_default_str()->check(numeric_option(open_low(0, 0.9)));
  t->add_option("--damping", tri.damping, "override the checkpoint's local damping")->check(numeric_option(closed(0, 0.99)));
  t->add_option("--save", tri.save, "checkpoint of the final state");
  add_common(t, common);

  CLI::App* e = app.add_subcommand("erode", "particle extraction at constant stress from a given eta");
  e->add_option("--in", ero.in, "packing checkpoint (isotropic state)")->required();
  e->add_option("--eta", ero.eta, "stress ratio q/p reached by triaxial loading before extraction")->required()
      ->check(numeric_option(open_high(0, 3)));
  e->add_option("--criterion", ero.criterion, "size | size-load")->required();
  e->add_option("--fe-max", ero.fe_max, "extracted mass fraction to stop at")->capture_default_str()->check(numeric_option(closed(1e-6, 0.5)));
  e->add_option("--out", ero.out, "time series CSV")->required();
  e->add_option("--p3", ero.p3, "confining stress (Pa); default: the checkpoint's servo target")
      ->check(numeric_option(closed(100, 100e6, "Pa")));
  e->add_option("--inertial-number", ero.inertial, "inertial number of the loading to eta")->capture_default_str()
      ->check(numeric_option(closed(1e-7, 1)));
  e->add_option("--batch-fe", ero.batch_fe, "mass fraction removed per equilibrium (0: one at a time)")->capture_default_str()
      ->check(numeric_option(closed(0, 0.5)));
  e->add_option("--budget", ero.budget, "steps allowed to find equilibrium after a removal")->capture_default_str()
      ->check(numeric_option(closed(100, 1e9)));
  e->add_option("--failure-strain", ero.failure_strain, "axial strain taken as failure")->capture_default_str()
      ->check(numeric_option(closed(1e-3, 0.9)));
  e->add_option("--continue-axial-strain", ero.continue_strain,
                "after a stable extraction, continue the triaxial to this axial strain")
      ->check(numeric_option(closed(0, 0.9)));
  e->add_option("--unbalanced", ero.unbalanced, "equilibrium threshold")->capture_default_str()->check(numeric_option(closed(1e-6, 1)));
  e->add_option("--removed", ero.removed, "CSV of the removed particles (identifier,radius,mp_normalised,fe)");
  e->add_option("--save", ero.save, "checkpoint of the final state");
  add_common(e, common);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::cout << app.version() << '\n';
    return 0;
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) {
      std::cout << (app.get_subcommands().empty() ? app.help() : app.get_subcommands().front()->help());
      return 0;
    }
    std::cerr << "suffusion-dem: " << error.what() << " (see --help)\n";
    return 2;
  }
  try {
    if (common.threads > 0) omp_set_num_threads(common.threads);
    if (p->parsed()) return run_pack(pack, common);
    if (t->parsed()) return run_triaxial(tri, common);
    if (e->parsed()) return run_erode(ero, common);
  } catch (const UsageError& error) {
    std::cerr << "suffusion-dem: " << error.what() << '\n';
    return 2;
  } catch (const std::invalid_argument& error) {
    std::cerr << "suffusion-dem: " << error.what() << '\n';
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "\nsuffusion-dem: error: " << error.what() << '\n';
    return 1;
  }
  return 1;
}
