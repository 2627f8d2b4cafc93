#pragma once
// What every law's implementation of law.hpp shares, written once: its state's copying through
// the interface and the batch loop.

#include "suffusion/material/law.hpp"

#include <cassert>
#include <memory>

namespace suffusion::material
{
/// A law's state derives from LawState<ItsOwnType> for clone and assign.
template <class Derived>
class LawState : public MaterialState
{
public:
  std::unique_ptr<MaterialState> clone() const override
  {
    return std::make_unique<Derived>(static_cast<const Derived &>(*this));
  }

  void assign(const MaterialState &other) override { static_cast<Derived &>(*this) = of(other); }

  /// This law's state behind an interface reference. A state of another law here is a caller's
  /// bug (checked in debug builds only: the batch loops call this for every point).
  static const Derived &of(const MaterialState &state)
  {
    assert(dynamic_cast<const Derived *>(&state) != nullptr);
    return static_cast<const Derived &>(state);
  }
  static Derived &of(MaterialState &state)
  {
    assert(dynamic_cast<Derived *>(&state) != nullptr);
    return static_cast<Derived &>(state);
  }
};

/// The batch loop of a law whose points are independent: `integrate_point(start, strain
/// increment, eroded fraction at the end or null, end, tangent or null)` → IntegrationReport, per
/// point. The eroded fraction is null when the batch has none (the laws without erosion ignore it).
template <class State, class PointIntegrator>
BatchReport integrate_batch(const PointBatch &batch, const PointIntegrator &integrate_point)
{
  BatchReport report;
  for (std::size_t i = 0; i < batch.size; ++i)
    fold_report(report, static_cast<int>(i),
                integrate_point(State::of(*batch.start[i]), batch.strain_increment[i],
                                batch.eroded_fraction_end ? &batch.eroded_fraction_end[i] : nullptr,
                                State::of(*batch.end[i]), batch.tangent ? &batch.tangent[i] : nullptr));
  return report;
}

/// A friction or dilatancy angle [degrees] with its tangent divided by a strength reduction
/// factor: atan(tan(angle) / factor). Throws std::invalid_argument unless factor is finite and > 0.
double reduced_angle_deg(double angle_deg, double factor);
}  // namespace suffusion::material
