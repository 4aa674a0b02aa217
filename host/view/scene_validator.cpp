#include "host/view/scene_validator.h"

#include "host/io/scene_file.h"
#include "host/io/scene_json.h"
#include "host/slicing/brick.h"
#include "host/slicing/distributed_renderer.h"

namespace dtvr {

ViewState::Validator make_scene_validator(VolumeCache& volumes, const RenderOptions& options) {
  return [&volumes, &options](const nlohmann::json& current, const nlohmann::json& patch) {
    Scene scene;
    // Volume paths in the view's scene are absolute, so any folder resolves them alike.
    const nlohmann::json next = patch_scene_json(current, patch, "/", &scene);
    const std::shared_ptr<const Volume> volume = volumes.get(next.at("volume").dump(), scene.volume);
    resolve_scene(scene, *volume);
    if (options.method == Method::Slicing) {
      const size_t bricks = make_bricks(*volume, scene.distribution.bricks).size();
      DistributedRenderer::check_scene(scene, bricks, options.distributed);
    }
    return next;
  };
}

}  // namespace dtvr
