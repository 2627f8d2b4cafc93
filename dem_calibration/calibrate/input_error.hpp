#pragma once
// Bad input to suffusion-calibrate (a file, a column, a key or an option): the tool exits 2 with
// the message, which names the file and the column or key, and writes no card.
#include <stdexcept>

namespace suffusion::calibration {

class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace suffusion::calibration
