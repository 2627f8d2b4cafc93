#include "suffusion/tools/number_text.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace suffusion::tools
{
bool parse_finite_number(const std::string &text, double &value)
{
  if (text.empty())
    return false;
  // strtod rather than stod: no exception for out-of-range text, and ERANGE overflow gives an
  // infinity that the finiteness test refuses.
  const char *begin = text.c_str();
  char *end = nullptr;
  value = std::strtod(begin, &end);
  return end != begin && end == begin + text.size() && std::isfinite(value);
}

std::string engineering(double value)
{
  if (std::isnan(value))
    return "nan";
  if (std::isinf(value))
    return value > 0 ? "inf" : "-inf";
  char text[32];
  // Plain where plain is short: 0, 0.9, 2.9, 100, 9999.
  if (value == 0 || (std::abs(value) >= 1e-3 && std::abs(value) < 1e4))
  {
    std::snprintf(text, sizeof text, "%.4g", value);
    return text;
  }
  int exponent = 3 * static_cast<int>(std::floor(std::log10(std::abs(value)) / 3));
  std::snprintf(text, sizeof text, "%.4g", value / std::pow(10.0, exponent));
  // Rounding to four digits can carry into the next group (999.99e3 -> 1000e3).
  if (std::abs(std::strtod(text, nullptr)) >= 1000)
  {
    exponent += 3;
    std::snprintf(text, sizeof text, "%.4g", value / std::pow(10.0, exponent));
  }
  return std::string(text) + "e" + std::to_string(exponent);
}
}  // namespace suffusion::tools
