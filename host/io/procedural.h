// Built-in generated volumes, for the default scene and for tests without data files.
#pragma once
#include <string>
#include <vector>

#include "host/core/volume.h"

namespace dtvr {

// Names: "head_phantom" (smooth 3D Shepp–Logan-like head, uint8), "sphere" (soft ball,
// uint8), "constant" (every voxel 255, uint8), "blobs" (smooth random Gaussian blobs,
// float32), "ct_head" (a CT head in HU + 1024 with sharp bone, air cavities, enamel and
// noise, uint16). Throws dtvr::Error for an unknown name or non-positive dims.
Volume make_procedural(const std::string& name, const glm::ivec3& dims);
std::vector<std::string> procedural_names();

}  // namespace dtvr
