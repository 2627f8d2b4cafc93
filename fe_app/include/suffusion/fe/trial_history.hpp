#pragma once
// What the rebuilt strength-reduction trials of a run found, for the reductions after them.
// A rebuilt trial at F replays gravity and the erosion history with the reduced strengths and
// lands on every strength-reduction time on its way, so the trial for a later time begins, step
// for step, with the trial at the same F for an earlier one. A later trial at that F therefore
// goes on from the state where the earlier one stopped, and an F that found no equilibrium on
// the way to an earlier time fails again without a solve: the answers of rebuilding every trial
// from the initial state, for the cost of the new part of the history only. How far each trial
// got also tells a failure that a weaker dike (a larger F) outlasted: Newton's reach, not margin.

#include "suffusion/fe/equilibrium.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace suffusion::fe
{
template <int dim>
class TrialHistory
{
public:
  /// `reuse_states` false: the history only says how far each trial got (furthest_above), and
  /// every trial is rebuilt from the initial state.
  explicit TrialHistory(bool reuse_states = true) : reuse_states_(reuse_states) {}

  struct Record
  {
    double factor = 0;
    double time = 0;        ///< the time the trial was to reach (0: gravity only)
    bool held = false;      ///< equilibrium all the way to `time`
    double next_step = 0;   ///< where it held: the erosion step a continuation from `time` takes
    /// Its smallest allowed gravity and erosion steps: a failure says nothing about a trial that
    /// may go smaller.
    double minimum_gravity_step = 0, minimum_erosion_step = 0;
    std::string reason;     ///< where it failed: why
    dealii::Tensor<1, dim> monitor;  ///< the monitor's displacement at its last converged step
    std::optional<double> time_reached;  ///< the time of that step (none: gravity failed)
    /// Where it held: every point's state at `time`.
    std::optional<typename Equilibrium<dim>::Snapshot> state;
    /// Where it failed: the mechanism, the last converged increment on its way.
    typename Equilibrium<dim>::Vector mechanism;
  };

  /// The record at F that a trial to `time` with these smallest steps can use instead of
  /// starting over: one that held at or before `time` (the trial goes on from its state), or one
  /// that failed on the way to a time at or before it with steps no larger (the trial fails
  /// again). None otherwise.
  const Record *usable(double factor, double time, double minimum_gravity_step, double minimum_erosion_step) const
  {
    if (!reuse_states_)
      return nullptr;
    for (const Record &record : records_)
      if (same_factor(record.factor, factor) && record.time <= time &&
          (record.held || (record.minimum_gravity_step <= minimum_gravity_step &&
                           record.minimum_erosion_step <= minimum_erosion_step)))
        return &record;
    return nullptr;
  }

  /// Of the trials at factors above `factor` (weaker dikes), the one that got furthest along the
  /// history and how far: the time it held to, or the time of its last converged step where it
  /// failed, or −1 where it failed under gravity. None without such a trial. Equilibrium at a
  /// larger F but not at a smaller one is not a margin the dike has: it is where Newton's reach
  /// near the limit decided (rounding, a step sequence), and the bisection on F assumes it away.
  std::optional<std::pair<double, double>> furthest_above(double factor) const
  {
    std::optional<std::pair<double, double>> furthest;
    for (const Record &record : records_)
      if (record.factor > factor && !same_factor(record.factor, factor))
      {
        const double progress = record.held ? record.time : record.time_reached.value_or(-1.0);
        if (!furthest || progress > furthest->second)
          furthest = std::make_pair(record.factor, progress);
      }
    return furthest;
  }

  /// The larger F whose trial got further along the history than `progress` (−1: under gravity)
  /// by half a smallest step at least, if one did: the times that step sequences sum to differ
  /// in their last bits, and that is no trial outlasting another.
  std::optional<double> outlasting(double factor, double progress, double smallest_step) const
  {
    const std::optional<std::pair<double, double>> furthest = furthest_above(factor);
    if (furthest && furthest->second > progress + 0.5 * smallest_step)
      return furthest->first;
    return std::nullopt;
  }

  /// Whether a trial that held should hand its state over (take_snapshot) with its record.
  bool keeps_states() const { return reuse_states_; }

  /// Keeps what a trial found, in place of the record at the same F.
  void store(Record record)
  {
    for (Record &kept : records_)
      if (same_factor(kept.factor, record.factor))
      {
        kept = std::move(record);
        return;
      }
    records_.push_back(std::move(record));
  }

  std::size_t size() const { return records_.size(); }

private:
  /// The bisections of a run halve the same brackets, so a factor they share is the same sum
  /// of the same numbers; the margin is for the round-off of a different order of additions.
  static bool same_factor(double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); }

  bool reuse_states_;
  std::vector<Record> records_;
};
}  // namespace suffusion::fe
