#pragma once
// A whole text cell or option value read as a finite number (no trailing characters, no NaN).
#include <cmath>
#include <string>

namespace suffusion::calibration {

inline bool parse_number(const std::string& text, double& value) {
  std::size_t used = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size() && std::isfinite(value);
}

}  // namespace suffusion::calibration
