#pragma once
// The range of values that a physical quantity can take, in its unit. Option values and card keys
// are checked against one of these, so that a value no soil, sample or run could have is refused
// before any work starts, with the range quoted in engineering notation.

#include <string>

namespace suffusion::tools
{
struct PhysicalRange
{
  double low = 0, high = 0;
  bool low_open = false, high_open = false;  ///< an open end excludes its bound
  std::string unit;                           ///< "Pa", "deg", "m", ... ; empty for a pure number

  /// False for NaN and for infinities, whatever the bounds.
  bool contains(double value) const;
  /// "(0, 1e9] Pa".
  std::string text() const;
  /// Empty when `value` lies in the range; otherwise the reason, e.g. "value 0 is out of range (0, 1e9] Pa".
  std::string violation(double value) const;
};

/// [low, high], (low, high], [low, high) and (low, high) in unit `unit`.
PhysicalRange closed(double low, double high, const std::string &unit = "");
PhysicalRange open_low(double low, double high, const std::string &unit = "");
PhysicalRange open_high(double low, double high, const std::string &unit = "");
PhysicalRange open(double low, double high, const std::string &unit = "");
}  // namespace suffusion::tools
