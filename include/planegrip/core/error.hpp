#pragma once

#include <stdexcept>
#include <string>

namespace planegrip {

/// Thrown for bad input: a file, a config field or an argument. The message names the thing
/// (file path, field, argument) and what is wrong with it. Expected failures of an algorithm
/// (no plane found, target out of reach) are statuses in result structs, never this.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace planegrip
