// What a patched scene must pass before the view takes it (POST /api/scene and the
// page's patches): the scene file's own rules (host/io/scene_json.h patch_scene_json),
// a volume that loads, a brick split that fits it, and nothing the renderer refuses
// up front — so that every rank can render what rank 0 accepted, and a bad patch is a
// 400 with its one-line message rather than a failed frame.
#pragma once
#include "host/methods/render.h"
#include "host/view/view_state.h"
#include "host/view/volume_cache.h"

namespace dtvr {

// `options` and `volumes` must outlive the validator.
ViewState::Validator make_scene_validator(VolumeCache& volumes, const RenderOptions& options);

}  // namespace dtvr
