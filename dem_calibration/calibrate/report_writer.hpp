#pragma once
// The calibration report in a directory: report.json (fitted values, standard errors,
// correlations, residuals per test, cost, wall time, warnings, where each test's state came from),
// curves.csv (data and fit at the fit's points) and fit.png (η and ε_v against ε_1, all tests,
// drawn by plot_fit.py with the system Python's matplotlib); for a fit to scalar targets
// report.json alone.
#include <string>

#include <nlohmann/json.hpp>

#include "fit_problem.hpp"
#include "target_fit_problem.hpp"

namespace suffusion::calibration {

/// The report as JSON; `command` is the command line that made it.
nlohmann::json report_json(const FitProblem& problem, const FitResult& result, const std::string& command);

/// Writes report.json and curves.csv into `directory` (which must exist), each atomically.
void write_report(const std::string& directory, const FitProblem& problem, const FitResult& result,
                  const std::string& command);

/// The report of a fit to scalar targets: per target its value, the law's at the start and at
/// the end, the residual; written as DIR/report.json.
nlohmann::json target_report_json(const TargetFitProblem& problem, const TargetFitResult& result,
                                  const std::string& command);
void write_target_report(const std::string& directory, const TargetFitProblem& problem, const TargetFitResult& result,
                         const std::string& command);

/// Runs plot_fit.py on DIR/curves.csv to make DIR/fit.png; warns on stderr and returns false if
/// Python or matplotlib is missing (the CSV has the data).
bool draw_fit(const std::string& directory);

}  // namespace suffusion::calibration
