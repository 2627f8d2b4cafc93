#pragma once
// The limits on one law run during a fit. A run near the edge of equilibrium can sub-step and
// halve its steps almost without end (minutes for one trial card). A sound card needs 2–5
// updates per step at the curve fit's default step strain, a very strong one 60; past these
// budgets the run counts as failed, which the optimizer treats as infeasible.
namespace suffusion::calibration {

constexpr int max_substeps_per_increment = 100;
constexpr long max_updates_per_step = 100;

}  // namespace suffusion::calibration
