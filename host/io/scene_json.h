// The scene as a JSON document again (SPEC §7): `dtvr view` answers GET /api/scene with
// the current scene as a complete scene file of SPEC §4, and applies POST /api/scene as a
// JSON merge patch (RFC 7386) that must leave a valid scene file.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "host/core/scene.h"

namespace dtvr {

// The inverse of parse_scene: every key it reads, written from the struct, so that
// parse_scene(scene_to_json(s), any_dir) equals s field by field. The volume path is
// absolute; keys whose absence means "choose for me" (reference_distance, "auto" slice
// spacing, light resolution, scattering spread, error target, volume overrides) are left
// out when the scene did not give them, also after resolve_scene filled them in.
nlohmann::json scene_to_json(const Scene& scene);

// Merges `patch` into `current` (RFC 7386: null removes a key, arrays are replaced
// whole) and validates the result as a scene file; base_dir resolves a relative volume
// path in the patch. Returns the canonical form (scene_to_json of the parsed scene) and,
// when `parsed` is not null, stores the parsed scene there. Throws dtvr::Error with
// parse_scene's one-line message, or "scene patch: expected a JSON object".
nlohmann::json patch_scene_json(const nlohmann::json& current, const nlohmann::json& patch,
                                const std::string& base_dir, Scene* parsed = nullptr);

}  // namespace dtvr
