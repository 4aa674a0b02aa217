// The scene of SPEC §4: what to render and how well (the scene file's sections as structs).
// Reading and validating a scene file is host/io/scene_file.h.
#pragma once
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "host/core/transfer_function.h"
#include "host/core/volume.h"

namespace dtvr {

struct VolumeDesc {
  std::string file;        // resolved path (relative paths are taken from the scene's folder)
  std::string procedural;  // or the name of a built-in generated volume (procedural.h)
  std::string dataset;     // HDF5 files: the dataset's path in the file, e.g. "/density"
  std::optional<glm::ivec3> dims;
  std::optional<VoxelType> type;
  bool big_endian = false;
  std::optional<glm::dvec3> spacing;
  std::optional<glm::dvec2> range;
};

enum class Projection { Perspective, Orthographic };

struct Camera {
  Projection projection = Projection::Perspective;
  glm::dvec3 eye{0, -600, 0};
  glm::dvec3 target{0, 0, 0};
  glm::dvec3 up{0, 0, 1};
  double fov_y_deg = 30.0;  // perspective
  double height = 1.0;      // orthographic: world-space height of the view
};

// Translucency (SPEC §2b, scene key light.scattering): besides the direct transmittance
// T, the medium scatters light forward into S_c, per colour channel c. Along the light's
// path (q: distance travelled from where the light enters the volume box)
//   dT/dq   = -sigma T                                       (T = 1 on entry)
//   dS_c/dq = albedo sigma T - k_c sigma S_c + (spread^2 sigma / 2) Lap S_c   (S_c = 0 on entry)
// with Lap the 2D Laplacian across the light: the scattered light is attenuated less
// (k_c < 1, and per channel: thin tissue glows red) and spreads sideways, its variance
// growing by spread^2 per unit of optical depth. Light at a point: T + S_c instead of T.
// Off (no block, or albedo 0): SPEC §2 exactly, with today's kernels and images.
struct Scattering {
  bool given = false;  // the scene has a light.scattering block
  double albedo = 0.8;
  glm::dvec3 indirect_attenuation{0.3, 0.5, 0.8};  // k_c, each in [0, 1]
  double spread = 0.0;  // world units; resolve_scene sets 2 x the smallest voxel spacing
  bool spread_given = false;
  bool on() const { return given && albedo > 0.0; }
  // With a sideways spread: what turns the planes along the light and couples bricks
  // beside each other slice by slice.
  bool spreads() const { return on() && spread > 0.0; }
};

struct Light {
  glm::dvec3 direction{0, 0, 1};  // unit, from the scene towards the light
  glm::dvec3 color{1, 1, 1};
  double ambient = 0.0;
  Scattering scattering;
};

struct ImageDesc {
  int width = 512;
  int height = 512;
  glm::dvec4 background{0, 0, 0, 1};
};

struct Quality {
  double slice_spacing = 0.0;  // world units; <= 0 means "auto" (resolved by resolve_scene)
  bool slice_spacing_auto = false;  // set by resolve_scene when it resolved "auto"
  int light_resolution = 512;
  bool light_resolution_given = false;  // by the scene or --light-resolution
  // RMS error against the integral of SPEC §2 to aim for; 0: none. With a target, "auto"
  // spacing and an unspecified light resolution are chosen by host/quality_planner.h.
  double error_target = 0.0;
  bool early_termination = true;
  int tf_table_size = 4096;  // entries of the device's transfer-function table
  // Light each sample through half of its own slab (midpoint rule) rather than with the
  // light of the previous slice: removes the one-slice lag of SPEC §2 at first order.
  bool light_midpoint = true;
  // Pre-integrated classification in the slicer: each sample classifies the ray segment
  // from the previous plane's sample through running integrals of the TF, so thin TF
  // features between samples are not stepped over (docs/preintegration.md).
  bool preintegrated = false;
  // With pre-integration: point samples along each opaque segment (alpha above 0.01),
  // each lit through its own stretch of light path, and two along opaque light segments;
  // 1: none (docs/preintegration.md, "Opaque segments").
  int sub_samples = 1;
  // Whether the slicer sub-samples opaque segments: they need pre-integration's segments.
  bool sub_sampled() const { return preintegrated && sub_samples > 1; }
};

struct Distribution {
  glm::ivec3 bricks{1, 1, 1};
  // The scene's distribution.bricks or --bricks named the split; else the job picks one
  // for its workers (host/cli/job_split.h automatic_bricks) and writes it into `bricks`.
  bool given = false;
};

struct Scene {
  VolumeDesc volume;
  TransferFunction transfer_function;
  bool reference_distance_given = false;  // else: min of the spacing in force
  Camera camera;
  Light light;
  ImageDesc image;
  Quality quality;
  Distribution distribution;
};

}  // namespace dtvr
