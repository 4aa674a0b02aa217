// Rendering a scene: by half-angle slicing on OpenCL devices (the bricks of the scene's
// distribution, in the paper's three passes), by ray casting with a 3D light volume on
// one OpenCL device (lightvolume_renderer.h), or by the reference integrator on the CPU.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "brick_renderer.h"
#include "communicator.h"
#include "distributed_renderer.h"
#include "image.h"
#include "scene.h"
#include "volume.h"

namespace dtvr {

enum class Method { Slicing, Reference, LightVolume };
Method parse_method(const std::string& name);  // "slicing" | "reference" | "lightvolume"

struct RenderOptions {
  Method method = Method::Slicing;
  DistributedOptions distributed;  // devices, kernel options, compositing, memory cap
  Communicator* ranks = nullptr;   // MPI ranks; nullptr: this process alone
  double reference_eye_step = 0, reference_light_step = 0;  // 0: the reference's defaults
  // Method::LightVolume: texels per side of the light volume (0: auto, see
  // LightVolumeOptions). It renders on the first of distributed.devices, in one process.
  int light_volume_resolution = 0;
};

struct RenderResult {
  Image image;
  nlohmann::json stats;  // what --stats writes
};

// The scene must be resolved against the volume (resolve_scene). Throws dtvr::Error.
RenderResult render(const Scene& scene, const Volume& volume, const RenderOptions& options);

// Front-to-back order of the bricks for the eye (pass 3's compositing order).
std::vector<int> eye_order(const std::vector<Brick>& bricks, const FrameSetup& frame);
// Composites framelet `f` behind what `image` holds ("under", premultiplied).
void composite_under(Image& image, const Framelet& f);
// The --stats fields of one pass.
nlohmann::json pass_stats_json(const PassStats& s);

}  // namespace dtvr
