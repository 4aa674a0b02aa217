// Rendering a scene: by half-angle slicing on OpenCL devices (the bricks of the scene's
// distribution, in the paper's three passes), by ray casting with a 3D light volume on
// one OpenCL device (lightvolume_renderer.h), or by the reference integrator on the CPU.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/slicing/brick_renderer.h"
#include "comm/communicator.h"
#include "host/slicing/distributed_renderer.h"
#include "host/methods/lightvolume_renderer.h"
#include "host/core/image.h"
#include "host/core/scene.h"
#include "host/core/volume.h"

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
  // Method::Reference, which can take minutes: called as rows of the image are done
  // (rows done, rows in all), one call at a time; the command line shows it.
  std::function<void(int, int)> progress;
};

struct RenderResult {
  Image image;
  nlohmann::json stats;  // what --stats writes
};

// The light-volume ray caster's settings from the render options (--device,
// --light-volume-resolution, --vector-width, --local-size).
LightVolumeOptions light_volume_options(const RenderOptions& options);

// The scene must be resolved against the volume (resolve_scene). Throws dtvr::Error.
RenderResult render(const Scene& scene, const Volume& volume, const RenderOptions& options);

}  // namespace dtvr
