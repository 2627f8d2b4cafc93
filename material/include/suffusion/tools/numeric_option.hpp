#pragma once
// The CLI11 check of a numeric command-line option, shared by every executable: the value must be a
// finite number (not nan, inf, empty or text) in its physical range. CLI11 prefixes the option's
// name, so a refusal reads "--p0: value 0 is out of range (0, 1e9] Pa".

#include "suffusion/tools/number_text.hpp"
#include "suffusion/tools/physical_range.hpp"

#include <CLI/CLI.hpp>

namespace suffusion::tools
{
inline CLI::Validator numeric_option(const PhysicalRange &range)
{
  return CLI::Validator(
    [range](std::string &text) -> std::string {
      double value = 0;
      if (!parse_finite_number(text, value))
        return "'" + text + "' is not a finite number";
      return range.violation(value);
    },
    range.text());
}
}  // namespace suffusion::tools
