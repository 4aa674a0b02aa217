#include "host/view/scene_validator.h"

#include "host/io/scene_file.h"
#include "host/io/scene_json.h"
#include "host/slicing/brick.h"

namespace dtvr {

namespace {

// The volume's shape without its voxels: make_bricks then checks the split and counts
// the bricks without scanning every voxel for the bricks' value ranges, which on frog
// took ~80 ms a patch on the server thread, so that patches at 60 a second queued up
// for seconds.
Volume shape_of(const Volume& volume) {
  Volume shape;
  shape.dims = volume.dims;
  shape.spacing = volume.spacing;
  shape.type = volume.type;
  return shape;
}

}  // namespace

ViewState::Validator make_scene_validator(VolumeCache& volumes, const RenderOptions& options) {
  return [&volumes, &options](const nlohmann::json& current, const nlohmann::json& patch) {
    Scene scene;
    // Volume paths in the view's scene are absolute, so any folder resolves them alike.
    const nlohmann::json next = patch_scene_json(current, patch, "/", &scene);
    const std::shared_ptr<const Volume> volume = volumes.get(next.at("volume").dump(), scene.volume);
    resolve_scene(scene, *volume);
    if (options.method == Method::Slicing) make_bricks(shape_of(*volume), scene.distribution.bricks);
    return next;
  };
}

}  // namespace dtvr
