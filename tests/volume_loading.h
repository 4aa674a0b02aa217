// For the tests of the volume readers: a file loaded as a scene's volume, the one-line
// error it gives, and a scene that is valid apart from its volume.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "host/core/error.h"
#include "host/core/scene.h"
#include "host/core/volume.h"
#include "host/io/scene_file.h"
#include "host/io/volume_io.h"

namespace dtvr::testing {

inline Volume load_file(const std::string& path) {
  VolumeDesc d;
  d.file = path;
  return load_volume(d);
}

// The message of the dtvr::Error that loading `path` throws, or "(no error)".
inline std::string load_error(const std::string& path) {
  try {
    load_file(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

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
