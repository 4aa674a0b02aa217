// A scene that is valid apart from its volume, for the tests of the volume readers: they
// parse `"volume": {...}` with the rest of a scene that the validator accepts.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "host/core/scene.h"
#include "host/io/scene_file.h"

namespace dtvr::testing {

inline Scene scene_with_volume(const nlohmann::json& volume, const std::string& base_dir) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "transfer_function": { "points": [[0, 1, 1, 1, 0.5]] },
    "camera": { "projection": "orthographic", "eye": [0, -10, 0], "target": [0, 0, 0], "height": 20 },
    "light": { "direction": [0, 0, 2] },
    "image": { "width": 16, "height": 8 }
  })");
  j["volume"] = volume;
  return parse_scene(j, base_dir);
}

}  // namespace dtvr::testing
