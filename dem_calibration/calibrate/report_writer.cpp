#include "report_writer.hpp"

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>

#include "suffusion/tools/atomic_file.hpp"

namespace suffusion::calibration {
namespace {

nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

/// What both reports share: the fitted keys with their errors and bounds, the ties, the
/// correlations and the optimizer's figures.
nlohmann::json least_squares_json(const LeastSquaresResult& result, const std::vector<TiedKey>& ties,
                                  const std::string& command) {
  nlohmann::json fitted = nlohmann::json::object();
  for (std::size_t k = 0; k < result.keys.size(); ++k)
    fitted[result.keys[k]] = {{"value", result.values[k]},
                              {"standard_error", number_or_null(result.standard_errors[k])},
                              {"start", result.start[k]},
                              {"lower", result.lower[k]},
                              {"upper", result.upper[k]}};
  nlohmann::json tied = nlohmann::json::object();
  for (const TiedKey& tie : ties) tied[tie.name] = tie.follows;
  nlohmann::json correlation = nullptr;
  if (result.correlation.size() > 0) {
    correlation = nlohmann::json::array();
    for (int i = 0; i < result.correlation.rows(); ++i) {
      nlohmann::json row = nlohmann::json::array();
      for (int j = 0; j < result.correlation.cols(); ++j) row.push_back(result.correlation(i, j));
      correlation.push_back(row);
    }
  }
  return {{"command", command},
          {"fitted", fitted},
          {"keys", result.keys},
          {"tied", tied},
          {"correlation", correlation},
          {"initial_cost", result.initial_cost},
          {"cost", result.final_cost},
          {"residual_variance", number_or_null(result.residual_variance)},
          {"residuals", result.residual_count},
          {"iterations", result.iterations},
          {"converged", result.converged},
          {"termination", result.termination},
          {"law_runs", result.residual_evaluations},
          {"wall_seconds", result.wall_seconds},
          {"warnings", result.warnings}};
}

}  // namespace

nlohmann::json report_json(const FitProblem& problem, const FitResult& result, const std::string& command) {
  nlohmann::json tests = nlohmann::json::array();
  for (std::size_t t = 0; t < problem.tests().size(); ++t) {
    const CalibrationTest& test = problem.tests()[t];
    const TestResidual& residual = result.tests[t];
    const material::ChangHicherParameters state = problem.test_parameters(result.values.data(), t);
    std::string density_source = "the card's N l^3/V moved to this e0 by Eq. 14";
    if (problem.contact_density_fitted())
      density_source = "fitted (at the card's e0), moved to this e0 by Eq. 14";
    else if (test.contact_density)
      density_source = test.contact_density_source;
    tests.push_back({{"file", test.curve.source},
                     {"confining", test.confining},
                     {"confining_source", test.confining_source},
                     {"e0", test.void_ratio},
                     {"e0_source", test.void_ratio_source},
                     {"contact_density", state.contact_density},
                     {"contact_density_source", density_source},
                     {"points", test.eps_axial.size()},
                     {"axial_strain_end", test.eps_axial.back()},
                     {"sign_convention", test.curve.flipped_stress || test.curve.flipped_strain
                                             ? "tension positive in the file, turned to compression positive"
                                             : "compression positive"},
                     {"rms_eta", residual.rms_eta},
                     {"rms_eps_vol", residual.rms_eps_vol},
                     {"model_failed", residual.model_failed}});
  }
  nlohmann::json report = least_squares_json(result, problem.tied(), command);
  report["tests"] = tests;
  report["weights"] = {{"eta_scale", problem.eta_scale()},
                       {"eps_vol_scale", problem.eps_vol_scale()},
                       {"volumetric_weight", problem.settings().volumetric_weight},
                       {"residual", "(model - data) / scale, the eps_vol ones times volumetric_weight"}};
  report["law_step_strain"] = problem.settings().step_strain;
  report["card"] = material::to_json(result.card);
  return report;
}

nlohmann::json target_report_json(const TargetFitProblem& problem, const TargetFitResult& result,
                                  const std::string& command) {
  nlohmann::json targets = nlohmann::json::array();
  for (const TargetResidual& target : result.targets)
    targets.push_back({{"name", target.name},
                       {"target", target.target},
                       {"scale", target.scale},
                       {"start_value", number_or_null(target.start_value)},
                       {"fitted_value", number_or_null(target.fitted_value)},
                       {"residual", number_or_null(target.residual)}});
  const TargetSet& set = problem.targets();
  nlohmann::json report = least_squares_json(result, problem.tied(), command);
  report["targets_file"] = set.source;
  report["targets"] = targets;
  report["conditions"] = {{"p0", set.p0}, {"envelope_pressures", set.envelope_pressures}, {"fe_max", set.fe_max}};
  report["residual"] = "(law - target) / scale";
  report["card"] = material::to_json(result.card);
  return report;
}

void write_target_report(const std::string& directory, const TargetFitProblem& problem, const TargetFitResult& result,
                         const std::string& command) {
  suffusion::tools::write_file_atomically(directory + "/report.json",
                                          target_report_json(problem, result, command).dump(2) + "\n");
}

void write_report(const std::string& directory, const FitProblem& problem, const FitResult& result,
                  const std::string& command) {
  suffusion::tools::write_file_atomically(directory + "/report.json",
                                          report_json(problem, result, command).dump(2) + "\n");
  suffusion::tools::AtomicFile curves(directory + "/curves.csv");
  auto& out = curves.stream();
  out << std::setprecision(10) << "test,file,confining,eps_axial,eta_data,eta_fit,eps_vol_data,eps_vol_fit\n";
  for (std::size_t t = 0; t < problem.tests().size(); ++t) {
    const CalibrationTest& test = problem.tests()[t];
    for (std::size_t i = 0; i < test.eps_axial.size(); ++i)
      out << t << ',' << test.curve.source << ',' << test.confining << ',' << test.eps_axial[i] << ','
          << test.eta[i] << ',' << result.curves[t].eta[i] << ',' << test.eps_vol[i] << ','
          << result.curves[t].eps_vol[i] << '\n';
  }
  curves.commit();
}

bool draw_fit(const std::string& directory) {
  const std::string command = "/usr/bin/python3 " SUFFUSION_SOURCE_DIR "/dem_calibration/calibrate/plot_fit.py '" +
                              directory + "/curves.csv' '" + directory + "/fit.png'";
  const bool drawn = std::system(command.c_str()) == 0;
  if (!drawn)
    std::cerr << "warning: " << directory << "/fit.png not drawn (" << command << " failed); curves.csv has the data\n";
  return drawn;
}

}  // namespace suffusion::calibration
