// The message of the dtvr::Error that f throws, or "(no error)": what a test compares
// against the one line dtvr prints.
#pragma once
#include <functional>
#include <string>

#include "host/core/error.h"

namespace dtvr::testing {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace dtvr::testing
