#pragma once
// The erosion stage: t advanced from 0 to the scene's end time, fe(x, t) from the field at every
// step, with step control. "Replay the erosion history to t" is written once (replay_erosion):
// the run's erosion and every rebuilt strength-reduction trial take it, with their own materials.

#include "suffusion/fe/fields.hpp"
#include "suffusion/fe/limit_path.hpp"
#include "suffusion/fe/step_control.hpp"

#include <array>
#include <functional>
#include <vector>

namespace suffusion::fe
{
/// One accepted erosion step.
struct ErosionRecord
{
  double time = 0, fe_max = 0;
  std::array<double, 3> monitor{};  ///< the monitor's displacement since gravity loading [m]
  double step = 0;                  ///< in t, from the last accepted step
  unsigned int iterations = 0;
};

struct ErosionResult
{
  bool completed = false;  ///< the end time was reached
  /// No equilibrium at the minimum step while the monitor's displacement rate ran away.
  bool runaway = false;
  /// The monitor's displacement rate in the last converged step over that in the first.
  double rate_ratio = 0;
  std::string reason;           ///< why the erosion stopped before the end time
  double time = 0, fe_max = 0;  ///< the last converged step
  double failed_at = 0;         ///< the time of the last step that found no equilibrium
  std::vector<ErosionRecord> records;
};

/// The times an erosion history up to `end` lands on: the strength-reduction times before it,
/// then `end`. The run's erosion and every rebuilt trial take the same ones, so that a trial for a
/// later time begins, step for step, with the trial for an earlier one.
std::vector<double> landing_times(const ErosionParameters &parameters, double end);

/// An erosion history: the scene's field driving the equilibrium with a set of materials (the
/// run's, or a strength-reduced copy).
template <int dim>
struct ErosionHistory
{
  const Scene &scene;
  Equilibrium<dim> &equilibrium;
  const MaterialSet &materials;
  const ErodedFractionField<dim> &field;
};

/// How far a replay got.
struct ErosionProgress
{
  bool reached = false;    ///< the end time
  double time = 0;         ///< of the last converged step (a landing time when reached)
  double next_step = 0;    ///< the step a replay from here would take
  unsigned int steps = 0, cutbacks = 0, iterations = 0;
  ContinuationResult failed_segment;  ///< the segment that found no equilibrium, when not reached
};

/// A segment of a replay to its landing time, from a time with a first and a minimum step.
using ErosionSegment = std::function<ContinuationResult(double from, double first_step, double minimum_step)>;

/// Replays the history from the converged state at `from` to `end`, segment by segment between the
/// landing times, each converged step accepted. `minimum_step` is read at each segment (the
/// failure handler may lower it). `after_attempt(t, outcome, fe max)` follows every attempted
/// step; `on_failure(segment, go_on)` may continue a segment that found no equilibrium (with
/// finer steps); `at_landing(t)` follows every landing time reached.
template <int dim>
ErosionProgress replay_erosion(const ErosionHistory<dim> &history, double from, double end, double first_step,
                               const double &minimum_step,
                               const std::function<void(double, const StepOutcome &, double)> &after_attempt,
                               const std::function<void(ContinuationResult &, const ErosionSegment &)> &on_failure = {},
                               const std::function<void(double)> &at_landing = {});

/// The run's erosion: from the state after gravity to the end time with the scene's materials and
/// steps. `at_time(t)` is called when a strength-reduction time is reached (the steps land on
/// them) and `after_step(record)` after every accepted step.
template <int dim>
ErosionResult erode(const Scene &scene, Equilibrium<dim> &equilibrium, const ErodedFractionField<dim> &field,
                    dealii::ConditionalOStream &log, const std::function<void(const ErosionRecord &)> &after_step,
                    const std::function<void(double)> &at_time);

/// The erosion past its last converged step as a work-controlled path with t the unknown
/// (Limit point/Method = continuation): the failure is the peak of t(ω), where equilibrium
/// starts to need less erosion, not more.
struct ErosionLimit
{
  LimitPath path;
  double fe_max = 0;  ///< the largest fe in the mesh at the path's largest t
};

/// From the converged state where `erosion` stopped; the points' fe are left at the path's last t.
template <int dim>
ErosionLimit erode_to_limit(const Scene &scene, Equilibrium<dim> &equilibrium, const ErodedFractionField<dim> &field,
                            const ErosionResult &erosion, dealii::ConditionalOStream &log);
}  // namespace suffusion::fe
