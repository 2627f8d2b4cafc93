#include "suffusion/tools/physical_range.hpp"

#include "suffusion/tools/number_text.hpp"

#include <cmath>

namespace suffusion::tools
{
bool PhysicalRange::contains(double value) const
{
  if (!std::isfinite(value))
    return false;
  const bool above_low = low_open ? value > low : value >= low;
  const bool below_high = high_open ? value < high : value <= high;
  return above_low && below_high;
}

std::string PhysicalRange::text() const
{
  return (low_open ? "(" : "[") + engineering(low) + ", " + engineering(high) + (high_open ? ")" : "]") +
         (unit.empty() ? "" : " " + unit);
}

std::string PhysicalRange::violation(double value) const
{
  if (std::isnan(value) || std::isinf(value))
    return "value " + engineering(value) + " is not a finite number";
  if (contains(value))
    return "";
  return "value " + engineering(value) + " is out of range " + text();
}

PhysicalRange closed(double low, double high, const std::string &unit)
{
  return {low, high, false, false, unit};
}

PhysicalRange open_low(double low, double high, const std::string &unit)
{
  return {low, high, true, false, unit};
}

PhysicalRange open_high(double low, double high, const std::string &unit)
{
  return {low, high, false, true, unit};
}

PhysicalRange open(double low, double high, const std::string &unit)
{
  return {low, high, true, true, unit};
}
}  // namespace suffusion::tools
