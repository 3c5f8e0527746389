#pragma once
// Test support: the message of the InputError a call throws.

#include <functional>
#include <string>

#include "planegrip/core/error.hpp"

namespace planegrip::testing {

/// What `call` throws as an InputError, or "no error".
inline std::string InputErrorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace planegrip::testing
