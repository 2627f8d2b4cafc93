#pragma once
// Numbers as users type them and as messages print them: one reader for every option value, card
// override and cell of an input file, one writer for every range quoted back to the user.

#include <string>

namespace suffusion::tools
{
/// Reads the whole of `text` as a finite number: no trailing characters, no NaN, no infinity, no
/// empty text. Returns false (leaving `value` unspecified) otherwise.
bool parse_finite_number(const std::string &text, double &value);

/// `value` with at most four significant digits, in engineering notation (the exponent a multiple
/// of 3) outside [0.001, 10000): 100e3, 1e9, 2.9, 0.05, 1e-6. A bound such as the largest double reads as 179.8e306, never as
/// the 309 digits of fixed notation.
std::string engineering(double value);
}  // namespace suffusion::tools
