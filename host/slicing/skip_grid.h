// Empty-space skipping for one brick: its device buffer tiled into 8^3 cells, each with
// the value range of every voxel a trilinear sample inside it reads (its own voxels and a
// one-voxel border), and the cells a transfer function can show anything in. Outside
// those cells every sample has opacity 0, so sweeping only them gives exactly the same
// image and light.
#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "host/core/transfer_function.h"
#include "host/core/volume.h"
#include "host/slicing/brick.h"
#include "host/slicing/slice_geometry.h"

namespace dtvr {

class SkipGrid {
 public:
  static constexpr int kCell = 8;  // voxels per cell edge

  // The cells of `brick`'s buffer and their value ranges; `tf` as its table of
  // `table_size` entries gives it decides which are visible.
  SkipGrid(const Volume& volume, const Brick& brick, const TransferFunction& tf, int table_size);
  // The same from the voxels of the brick's buffer, already read (`buffer` is that box):
  // one read serves the grid, the brick's value range and its upload.
  SkipGrid(const Volume& volume, const VoxelBox& buffer, const TransferFunction& tf, int table_size);
  void set_transfer_function(const TransferFunction& tf, int table_size);
  // Grows every visible cell by `margin` world units on each side (pre-integration's
  // longest segment, see preintegration_margin in host/slicing/segment_length.h).
  void set_margin(double margin);
  // Tiles the buffer of `brick` anew (after its ghost layer grew), reading its voxels.
  void retile(const Brick& brick);

  glm::ivec3 cells() const { return cells_; }
  // Raw value range of cell `c` with its border; lo > hi when it has no number (all NaN).
  float value_min(const glm::ivec3& c) const { return min_[id(c)]; }
  float value_max(const glm::ivec3& c) const { return max_[id(c)]; }
  // World boxes of the cells the TF does not hide (max_table_opacity > 0, or no number
  // in the range), grown by the margin; cells on the buffer's faces reach to infinity
  // outwards (every sample clamped onto them reads them). The region is their bounding
  // box (empty when no cell is visible).
  const std::vector<Box>& visible_cells() const { return visible_cells_; }
  const Box& visible_region() const { return visible_; }

 private:
  size_t id(const glm::ivec3& c) const { return (size_t(c.z) * cells_.y + c.y) * cells_.x + c.x; }
  void compute_ranges(const VoxelBox& buffer);
  bool cell_visible(size_t id) const;
  Box cell_box(const glm::ivec3& c) const;
  void update_visible();

  const Volume& volume_;
  glm::ivec3 origin_{0}, cells_{0};  // the buffer's first voxel, cells per axis
  std::vector<float> min_, max_;
  TransferFunction tf_;
  int table_size_ = 0;
  double margin_ = 0;
  Box visible_;
  std::vector<Box> visible_cells_;
};

}  // namespace dtvr
