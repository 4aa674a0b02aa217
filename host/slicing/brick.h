// Axis-aligned bricks of a volume (the paper's §4): the voxel range each brick owns, its
// world box, and the buffer range it needs on a device (its voxels plus one ghost voxel
// on each side that trilinear sampling at its faces reads, clamped to the volume).
#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "host/slicing/slice_geometry.h"
#include "host/core/volume.h"

namespace dtvr {

struct Brick {
  int id = 0;
  glm::ivec3 index{0};             // position in the brick grid
  glm::ivec3 voxel_lo{0}, voxel_hi{0};  // owned voxels [lo, hi)
  Box box;                         // world box of the owned voxels' cells
  glm::bvec3 hi_inclusive{true};   // max face on the volume's max side
  glm::ivec3 buf_origin{0}, buf_dims{0};  // device buffer: owned voxels plus ghosts
  // Raw value range of every voxel a sample inside the box can read (owned voxels and
  // one ghost layer): what decides, under a TF, whether the brick can show anything.
  double value_min = 0, value_max = 0;
};

// value_min and value_max of the brick's buffer range (buf_origin, buf_dims), taken from
// `box`, which holds it and may be larger (a renderer's buffer with a wider ghost layer,
// read once for its skip grid and upload too). make_bricks does it for a resident volume
// (in place, no copy); the distributed renderer for the bricks of a volume read on demand.
void set_value_range(Brick& brick, const VoxelBox& box);

// Whether any sample of the brick can have a non-zero opacity under `tf`.
struct TransferFunction;
bool brick_visible(const Brick& brick, const Volume& volume, const TransferFunction& tf, int table_size);

// Splits `dims` into counts.x * counts.y * counts.z bricks, sizes differing by at most one
// voxel along each axis. Value ranges come from the voxels of a resident volume; those of
// a volume read on demand are left open (any value) until set_value_range. Throws dtvr::Error when a count exceeds the voxels on its axis.
std::vector<Brick> make_bricks(const Volume& volume, const glm::ivec3& counts);

// Each brick's own voxel count: the cost by which bricks are placed on workers.
std::vector<double> brick_costs(const std::vector<Brick>& bricks);

// The brick with a buffer reaching `ghost` voxels beyond its own on every side (clamped
// to the volume). One ghost voxel is what trilinear sampling needs; the pass-2 light
// sweep over the brick grown by the light margin needs more.
Brick with_ghost(const Brick& brick, const Volume& volume, int ghost);
// The brick with a buffer that also holds every voxel a sample in the world box `region`
// reads, with `ghost` more on each side (clamped to the volume); never smaller than its own.
Brick with_buffer_covering(const Brick& brick, const Volume& volume, const Box& region, int ghost);
// Ghost voxels a brick needs to sweep `margin` world units beyond its box.
int ghost_for_margin(const Volume& volume, double margin);

// Voxel values of the brick's buffer range, converted to the device's voxel type
// (uint8 and uint16 stay, int16 and float32 become float). Returns bytes.
std::vector<uint8_t> brick_voxels(const Volume& volume, const Brick& brick);
// The same into `out`, brick_voxel_bytes() long (a mapped device buffer: no host copy).
void read_brick_voxels(const Volume& volume, const Brick& brick, uint8_t* out);
// The voxels of `box` converted to the device's voxel type into `out`.
void device_voxels(const VoxelBox& box, uint8_t* out);
size_t brick_voxel_bytes(const Volume& volume, const Brick& brick);
// Zero bytes a device voxel buffer carries after its last voxel: kernels/sampling.h reads
// narrow voxels as the 32-bit word at a voxel's address (a row's two neighbours in one
// gather), and the last voxel's word reaches up to 3 bytes further.
constexpr size_t kVoxelPadding = 4;
// Device type of a volume: "uchar", "ushort" or "float", and its size in bytes.
const char* device_voxel_type(VoxelType type);
size_t device_voxel_size(VoxelType type);

// Whether brick `a` can stand before brick `b` along a ray travelling in direction `dir`:
// no axis on which `a` lies downstream of `b` (and the same index on axes the ray does
// not move along). For axis-aligned bricks this orders every ray's crossing.
bool precedes_along(const Brick& a, const Brick& b, const glm::dvec3& dir);

}  // namespace dtvr

namespace dtvr {
// Key of the eye's visibility order: the sum over axes of the distance from `eye` to the
// brick's extent on that axis. A ray from `eye` moves away from it on every axis, so a
// brick it crosses first has a key no larger than one it crosses later: sorting by the
// key gives a front-to-back order. Orthographic views pass an eye far behind the volume.
double visibility_key(const Brick& brick, const glm::dvec3& eye);
}  // namespace dtvr
