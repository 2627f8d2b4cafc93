// suffusion-point: the material-point driver of the Chang–Hicher law. Parses, runs, writes.

#include "load_tests.hpp"

#include "suffusion/material/card.hpp"
#include "suffusion/material/chang_hicher_parameters.hpp"
#include "suffusion/material/law_registry.hpp"
#include "suffusion/tools/atomic_file.hpp"
#include "suffusion/tools/command_line_error.hpp"
#include "suffusion/tools/interruption.hpp"
#include "suffusion/tools/numeric_option.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <iostream>

using namespace suffusion::material;
using suffusion::tools::AtomicFile;
using suffusion::tools::closed;
using suffusion::tools::numeric_option;
using suffusion::tools::open_low;

namespace
{
/// JSON null where a number is not finite: no NaN is ever written as a result.
nlohmann::json number_or_null(double value)
{
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}
}  // namespace

int main(int argc, char **argv)
{
  suffusion::tools::exit_cleanly_on_interruption();
  CLI::App app{"suffusion-point: drives the erosion-aware Chang-Hicher law at one material point"};
  app.set_version_flag("--version", std::string("suffusion-point ") + SUFFUSION_VERSION);
  // Every law's card keys, from the registry (material/README.md's card tables are this output).
  app.add_option_function<std::string>(
       "--print-card-keys",
       [](const std::string &format) {
         std::cout << (format == "json" ? card_keys_json().dump(2) + "\n" : card_keys_markdown());
         throw CLI::Success();
       },
       "print every law's card keys (markdown or json) and exit")
    ->check(CLI::IsMember({"markdown", "json"}));
  std::string card_path, test, out_path, summary_path;
  LoadTestOptions o;
  app.add_option("--card", card_path, "material card (JSON)")->required();
  app.add_option("--test", test,
                 "isotropic, drained-triaxial, undrained-triaxial, oedometer, erosion, or a path file "
                 "(CSV: fe,mode11,inc11,...,mode23,inc23; mode strain|stress, one row per step)")
    ->required();
  app.add_option("--out", out_path, "CSV time series")->required();
  app.add_option("--summary", summary_path, "summary JSON");
  app.add_option("--p0", o.p0, "isotropic consolidation stress [Pa]")->capture_default_str()->check(numeric_option(closed(100, 100e6, "Pa")));
  app.add_option("--axial-strain", o.axial_strain, "axial strain at the end of a triaxial or oedometer test")
    ->capture_default_str()->check(numeric_option(open_low(0, 0.9)));
  app.add_option("--eta", o.eta, "erosion: stress ratio q/p reached before extraction")
    ->capture_default_str()->check(numeric_option(closed(0, 2.9)));
  app.add_option("--fe-max", o.fe_max, "erosion: eroded fraction at the end")->capture_default_str()->check(numeric_option(closed(0, 0.9)));
  app.add_option("--continue-axial-strain", o.continue_axial_strain,
                 "erosion: drained triaxial of the degraded sample afterwards (axial strain)")
    ->capture_default_str()->check(numeric_option(closed(0, 0.9)));
  app.add_option("--failure-strain", o.failure_strain, "erosion: axial strain since extraction began that is failure")
    ->capture_default_str()->check(numeric_option(closed(1e-6, 0.9)));
  app.add_option("--steps", o.steps, "steps of the main stage (0: the test's default)")->capture_default_str()->check(numeric_option(closed(0, 10e6)));
  app.add_option("--tol", o.tolerance, "relative stress error per step (0: the card's)")->capture_default_str()->check(numeric_option(closed(0, 0.1)));
  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::ParseError &error)
  {
    return suffusion::tools::command_line_exit(app, error, "suffusion-point");
  }

  try
  {
    const MaterialCard card = read_card(card_path);
    if (card.model != "chang-hicher")
    {
      std::cerr << "suffusion-point: " << card_path << ": key 'model': the driver runs 'chang-hicher' cards, got '"
                << card.model << "'\n";
      return 2;
    }
    const ChangHicherIntegrator law(card.parameters_as<ChangHicherParameters>());
    const LoadTestResult result = run_load_test(law, test, o);

    AtomicFile csv(out_path);
    csv.stream() << std::setprecision(10);
    csv.stream() << "step,eps_axial,eps_vol,p,q,eta,e,fe,sigma_axial,sigma_lateral,eps_lateral,"
                    "max_mobilised,stage\n";
    double peak_eta = 0;
    for (const LoadRecord &r : result.records)
    {
      const double eta = stress_ratio(r.stress);
      peak_eta = std::max(peak_eta, eta);
      csv.stream() << r.step << ',' << r.strain[0] << ',' << volumetric_strain(r.strain) << ','
                   << mean_stress(r.stress) << ',' << deviatoric_stress(r.stress) << ',' << eta << ','
                   << r.void_ratio << ',' << r.eroded_fraction << ',' << r.stress[0] << ','
                   << r.stress[2] << ',' << r.strain[2] << ',' << r.mobilised << ',' << r.stage << '\n';
    }
    csv.commit();

    const LoadRecord &last = result.records.back();
    if (!summary_path.empty())
    {
      nlohmann::json summary = {
        {"test", test},
        {"card", card_path},
        {"failed", result.failed},
        {"failure_reason", result.failure_reason},
        {"fe_at_failure", result.fe_at_failure >= 0 ? nlohmann::json(result.fe_at_failure) : nlohmann::json(nullptr)},
        {"peak_eta", peak_eta},
        {"peak_friction_deg", friction_angle_deg(peak_eta)},
        {"final_eta", stress_ratio(last.stress)},
        {"eps_axial_final", last.strain[0]},
        {"eps_vol_final", volumetric_strain(last.strain)},
        {"e_final", last.void_ratio},
        {"wall_seconds", result.wall_seconds},
        {"updates", result.updates},
        {"us_per_update", number_or_null(result.updates > 0 ? 1e6 * result.wall_seconds / result.updates : NAN)}};
      AtomicFile json(summary_path);
      json.stream() << summary.dump(2) << '\n';
      json.commit();
    }
    std::cout << test << ": " << (result.failed ? "FAILED (" + result.failure_reason + ")" : "stable")
              << ", peak eta " << peak_eta << ", final axial strain " << last.strain[0] << ", "
              << result.updates << " updates in " << result.wall_seconds << " s\n";
    return 0;
  }
  catch (const CardError &error)
  {
    std::cerr << "suffusion-point: " << error.what() << '\n';
    return 2;
  }
  catch (const std::invalid_argument &error)
  {
    std::cerr << "suffusion-point: " << error.what() << '\n';
    return 2;
  }
  catch (const std::exception &error)
  {
    std::cerr << "suffusion-point: " << error.what() << '\n';
    return 1;
  }
}
