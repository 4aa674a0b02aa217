// Scene files (SPEC §4): parse_scene() validates every key and reports errors with the
// key's path; default_scene() is the embedded default; resolve_scene() fills what
// depends on the loaded volume.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "host/core/scene.h"
#include "host/core/volume.h"

namespace dtvr {

// Parses and validates a scene (SPEC §4). base_dir resolves relative volume paths.
// Throws dtvr::Error("key.path: what is wrong").
Scene parse_scene(const nlohmann::json& j, const std::string& base_dir);
Scene load_scene_file(const std::string& path);
// The embedded default scene: a procedural head phantom with visible volumetric shadows.
Scene default_scene();

// Fills what depends on the loaded volume: reference_distance default and "auto"
// slice spacing (half the smallest voxel spacing).
void resolve_scene(Scene& scene, const Volume& volume);

}  // namespace dtvr
