// dtvr::Error — the one exception type for bad input and failed resources.
// Its message is the single line the command-line tool prints before exiting non-zero
// (SPEC §5): it names what is wrong, e.g. "camera.fov_y_deg: expected a number in (0, 180)".
#pragma once
#include <stdexcept>
#include <string>

namespace dtvr {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace dtvr
