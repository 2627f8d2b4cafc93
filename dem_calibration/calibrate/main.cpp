// suffusion-calibrate: fits a Chang–Hicher card to drained triaxial curves or to scalar targets (argument
// parsing and files only; the fits are fit_problem and target_fit_problem, the report report_writer).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "fit_problem.hpp"
#include "input_error.hpp"
#include "report_writer.hpp"
#include "scalar_targets.hpp"
#include "suffusion/material/card.hpp"
#include "suffusion/material/chang_hicher_parameters.hpp"
#include "suffusion/tools/atomic_file.hpp"
#include "suffusion/tools/command_line_error.hpp"
#include "suffusion/tools/interruption.hpp"
#include "suffusion/tools/numeric_option.hpp"
#include "target_fit_problem.hpp"
#include "triaxial_curve.hpp"

namespace calibration = suffusion::calibration;
namespace material = suffusion::material;
using suffusion::tools::closed;
using suffusion::tools::numeric_option;

namespace {

/// The directory a file will be written into must exist before the fit spends its time.
void require_directory_of(const std::string& path, const std::string& option) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw calibration::InputError(option + " " + path + ": directory '" + parent.string() + "' does not exist");
}

/// The fit's outcome on stdout, its warnings on stderr.
void print_summary(const calibration::LeastSquaresResult& result, const std::vector<calibration::TiedKey>& tied,
                   std::size_t count, const char* what) {
  std::cout << "fitted " << result.keys.size() << " keys to " << count << ' ' << what << " in " << result.iterations
            << " iterations, " << result.residual_evaluations << " evaluations, " << result.wall_seconds
            << " s; cost " << result.initial_cost << " -> " << result.final_cost << '\n';
  for (std::size_t k = 0; k < result.keys.size(); ++k)
    std::cout << "  " << result.keys[k] << " = " << result.values[k] << " +- " << result.standard_errors[k] << '\n';
  for (const calibration::TiedKey& tie : tied) std::cout << "  " << tie.name << " = " << tie.follows << '\n';
  for (const std::string& warning : result.warnings) std::cerr << "warning: " << warning << '\n';
}

/// The keys a fit to scalar targets varies by default: those the seed does not print.
std::vector<std::string> default_target_keys() { return {"kp_over_kn", "kt_over_kn", "contact_density"}; }

}  // namespace

int main(int argc, char** argv) {
  suffusion::tools::exit_cleanly_on_interruption();
  CLI::App app{"suffusion-calibrate: fits the Chang-Hicher card to drained triaxial curves (CSV with columns "
               "eps_axial, eps_vol, p, q; compression positive, Pa) or to scalar targets (--targets)"};
  app.set_version_flag("--version", std::string("suffusion-calibrate ") + SUFFUSION_VERSION);
  std::vector<std::string> triaxial_files, fit, fixes, bounds, ties;
  std::string out_path, report_directory, start_path, targets_path;
  calibration::TestOptions test_options;
  calibration::FitSettings settings;
  bool no_figure = false;
  CLI::Option* triaxial_option =
      app.add_option("--triaxial", triaxial_files, "drained triaxial CSV files, comma-separated")->delimiter(',');
  CLI::Option* targets_option = app.add_option(
      "--targets", targets_path,
      "scalar targets (JSON: envelope_friction_deg, degraded_friction_deg, peak_contraction, critical_state_ratio) "
      "instead of curves; default --fit kp_over_kn,kt_over_kn,contact_density");
  triaxial_option->excludes(targets_option);
  app.add_option("--out", out_path, "the fitted card (JSON)")->required();
  app.add_option("--report", report_directory, "report directory: report.json, curves.csv, fit.png");
  app.add_option("--start", start_path, "start card (default: the seed's Table 2)");
  app.add_option("--fit", fit,
                 "keys to fit, comma-separated (default e_ref,lambda,phi_mu_deg,m,kp_over_kn with --tie "
                 "phi_0_deg=phi_mu_deg: the law sees e_ref, lambda and phi_mu only through (e_c/e)^m tan(phi_mu), "
                 "so with phi_0 free they are not separable)")
      ->delimiter(',');
  app.add_option("--tie", ties, "KEY=FITTED: KEY takes the fitted key's value (repeatable; default with --fit "
                                "omitted: phi_0_deg=phi_mu_deg)");
  app.add_option("--fix", fixes, "KEY=VALUE set in the start card and not fitted (repeatable)");
  app.add_option("--bound", bounds, "KEY=LOW:HIGH for a fitted key (repeatable)");
  app.add_option("--confining", test_options.confining, "confining stress per test [Pa] (default: from the data)")
      ->delimiter(',')
      ->check(numeric_option(closed(100, 100e6, "Pa")))
      ->excludes(targets_option);
  app.add_option("--e0", test_options.void_ratio,
                 "initial void ratio per test (default: column e or porosity, else the start card's e0)")
      ->delimiter(',')
      ->check(numeric_option(closed(0.1, 5)))
      ->excludes(targets_option);
  app.add_option("--points", test_options.points, "points per curve in the fit")
      ->capture_default_str()
      ->check(numeric_option(closed(3, 100e3)))
      ->excludes(targets_option);
  app.add_option("--grading-cube-ratio", test_options.grading_cube_ratio,
                 "mean d^3 / (mean d)^3 of the grains, for N l^3/V from coordination and porosity (1.25: the DEM's "
                 "default grading, uniform in diameter with d_max/d_min = 3)")
      ->capture_default_str()
      ->check(numeric_option(closed(1, 100)))
      ->excludes(targets_option);
  app.add_option("--step-strain", settings.step_strain, "axial strain per law step")
      ->capture_default_str()
      ->check(numeric_option(closed(1e-7, 0.1)))
      ->excludes(targets_option);
  app.add_option("--tol", settings.tolerance, "the law's relative stress error per step (0: the card's)")
      ->capture_default_str()
      ->check(numeric_option(closed(0, 0.1)));
  app.add_option("--volumetric-weight", settings.volumetric_weight, "weight of the eps_vol residuals against eta's")
      ->capture_default_str()
      ->check(numeric_option(closed(0, 1e6)))
      ->excludes(targets_option);
  app.add_option("--max-iterations", settings.max_iterations)->capture_default_str()->check(numeric_option(closed(1, 100e3)));
  app.add_option("--threads", settings.threads, "tests evaluated in parallel")
      ->capture_default_str()
      ->check(numeric_option(closed(1, 1024)));
  app.add_flag("--progress", settings.progress, "one line per iteration on stderr");
  app.add_flag("--no-figure", no_figure, "do not draw fit.png in the report directory")->excludes(targets_option);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return suffusion::tools::command_line_exit(app, error, "suffusion-calibrate");
  }
  if (triaxial_files.empty() && targets_path.empty()) {
    std::cerr << "suffusion-calibrate: one of --triaxial or --targets is required\n";
    return 2;
  }

  try {
    std::string command = "suffusion-calibrate";
    for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
    material::ChangHicherParameters start;
    if (!start_path.empty()) {
      const material::MaterialCard card = material::read_card(start_path);
      if (card.model != "chang-hicher")
        throw calibration::InputError(start_path + ": key 'model': the calibration fits 'chang-hicher' cards, got '" +
                                      card.model + "'");
      start = card.parameters_as<material::ChangHicherParameters>();
    }
    // Without --fit, the default keys less the fixed ones, and the default tie where both its
    // keys remain free.
    const std::vector<std::string> fixed = calibration::fixed_key_names(fixes);
    const auto is_fixed = [&](const std::string& name) { return std::count(fixed.begin(), fixed.end(), name) > 0; };
    if (fit.empty() && !targets_path.empty()) {
      for (const std::string& name : default_target_keys())
        if (!is_fixed(name)) fit.push_back(name);
    } else if (fit.empty()) {
      for (const std::string& name : calibration::default_fitted_keys())
        if (!is_fixed(name)) fit.push_back(name);
      if (ties.empty() && !is_fixed("phi_0_deg") && !is_fixed("phi_mu_deg")) ties = calibration::default_tied_keys();
    }
    start = calibration::apply_fixed_keys(start, fixes, fit);
    const std::vector<calibration::FittedKey> keys = calibration::select_fitted_keys(fit, bounds, start);
    const std::vector<calibration::TiedKey> tied = calibration::select_tied_keys(ties, keys, fixed);
    if (!targets_path.empty()) {
      const calibration::TargetFitProblem problem(calibration::read_targets(targets_path), keys, tied, start,
                                                  settings.tolerance,
                                                  {settings.max_iterations, settings.threads, settings.progress});
      // As for curves below: nothing is created before every input is read.
      if (!report_directory.empty()) std::filesystem::create_directories(report_directory);
      require_directory_of(out_path, "--out");
      const calibration::TargetFitResult result = problem.solve();
      if (result.optimizer_failed) throw std::runtime_error("the optimizer failed: " + result.termination);
      suffusion::tools::write_file_atomically(out_path, material::to_json(result.card).dump(2) + "\n");
      if (!report_directory.empty()) calibration::write_target_report(report_directory, problem, result, command);
      print_summary(result, tied, problem.targets().targets.size(), "targets");
      for (const calibration::TargetResidual& target : result.targets)
        std::cout << "  target " << target.name << ": " << target.target << ", law " << target.start_value << " -> "
                  << target.fitted_value << " (residual " << target.residual << ")\n";
      return 0;
    }
    test_options.contact_density_from_data = !is_fixed("contact_density");

    std::vector<calibration::TriaxialCurve> curves;
    for (const std::string& file : triaxial_files) curves.push_back(calibration::read_triaxial_curve(file));
    const calibration::FitProblem problem(calibration::make_calibration_tests(curves, test_options, start.e0), keys,
                                          tied, start, settings);
    // Only once every input is read, so that a refused input leaves nothing behind; the report
    // directory before the card's, which may lie in it; both before the fit spends its time.
    if (!report_directory.empty()) std::filesystem::create_directories(report_directory);
    require_directory_of(out_path, "--out");
    const calibration::FitResult result = problem.solve();
    if (result.optimizer_failed)
      throw std::runtime_error("the optimizer failed: " + result.termination);

    suffusion::tools::write_file_atomically(out_path, material::to_json(result.card).dump(2) + "\n");
    if (!report_directory.empty()) {
      calibration::write_report(report_directory, problem, result, command);
      if (!no_figure) calibration::draw_fit(report_directory);
    }
    print_summary(result, tied, curves.size(), "tests");
    return 0;
  } catch (const material::CardError& error) {
    std::cerr << "suffusion-calibrate: " << error.what() << '\n';
    return 2;
  } catch (const std::invalid_argument& error) {
    std::cerr << "suffusion-calibrate: " << error.what() << '\n';
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "suffusion-calibrate: " << error.what() << '\n';
    return 1;
  }
}
